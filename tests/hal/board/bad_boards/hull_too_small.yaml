# expect: hull_too_small.yaml:7: capacities.pmd.max_hull_vertices: must be in [4, 1024], got 3
format_version: 1
name: triangle
backend: sim
ring_buffers: 4
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 3}
