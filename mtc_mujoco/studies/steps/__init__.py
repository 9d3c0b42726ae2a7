"""The step studies: MuJoCo's time step, integrator and junction bead against the bond graph."""
