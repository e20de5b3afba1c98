# expect: yaml_syntax.yaml:7: YAML syntax error: end of map flow not found
format_version: 1
name: broken
backend: sim
ring_buffers: 4
capacities: {pmd: {max_objects: 8
