# A.e / B.b fusion over cameras, C.b distance and C.c distance fusion (FUSION.md).
vigil_add_library(vigil_gateway_fusion SOURCES grow.cpp fusion.cpp DEPS vigil_geometry vigil_pipeline
                  vigil_wire)
