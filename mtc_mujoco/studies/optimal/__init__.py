"""The optimal jump: the excitation that maximises the free jump, by direct collocation."""
