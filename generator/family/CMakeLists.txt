empcc_layer(family
  SOURCES family.cpp
  DEPS empcc_explore empcc_pipeline)
