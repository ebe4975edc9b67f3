empcc_layer(tools
  SOURCES native.cpp controller_dir.cpp verify.cpp plot.cpp
  DEPS empcc_pipeline)
