"""The free jump under Table 1, and the body load that lets the paper's 2600 N be reached in
contact.
"""
