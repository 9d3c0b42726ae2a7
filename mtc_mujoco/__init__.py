"""mtc_mujoco: bond-graph and MuJoCo reproduction of a muscle-tendon jump model."""
