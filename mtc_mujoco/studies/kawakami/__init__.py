"""Kawakami et al. (2002)'s protocol in the model: the CM and NoCM plantar flexions."""
