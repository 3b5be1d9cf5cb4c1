"""The simulated world: world files, the pymunk space, the synthetic camera, range sensors."""
