# expect: capacity_zero.yaml:7: capacities.pmd.max_objects: must be in [1, 1024], got 0
format_version: 1
name: zero
backend: sim
ring_buffers: 4
capacities:
  pmd: {max_objects: 0, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
