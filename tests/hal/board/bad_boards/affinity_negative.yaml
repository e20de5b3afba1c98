# expect: affinity_negative.yaml:6: cpu_affinity[0]: must be in [0, 1023], got -1
format_version: 1
name: negative
backend: sim
ring_buffers: 4
cpu_affinity: [-1]
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
