"""The Hill muscle's report section: the CM and NoCM jumps, the curve sets and the maximal-effort
jumps.
"""
