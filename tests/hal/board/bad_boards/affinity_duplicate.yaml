# expect: affinity_duplicate.yaml:6: cpu_affinity[1]: core 0 is listed twice
format_version: 1
name: twice
backend: sim
ring_buffers: 4
cpu_affinity: [0, 0]
capacities:
  pmd: {max_objects: 8, max_unseen_objects: 8, max_pixels_per_object: 19200, max_hull_vertices: 16}
