format_version: 1
name: bad-ring
backend: sim
ring_buffers: 1
cpu_affinity: []
max_datagram: 1472
capacities:
  pmd: {max_objects: 32, max_unseen_objects: 64, max_pixels_per_object: 19200, max_hull_vertices: 64}
