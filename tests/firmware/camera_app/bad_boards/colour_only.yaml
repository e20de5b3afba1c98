# A board built for colour cameras only: a PMD camera on it is an error naming this file.
format_version: 1
name: colour-only
backend: sim
ring_buffers: 4
cpu_affinity: []
max_datagram: 1472
capacities:
  colour: {max_objects: 32, max_unseen_objects: 16, max_pixels_per_object: 65536, max_hull_vertices: 64}
