empcc_layer(tools
  SOURCES native.cpp controller_dir.cpp verify.cpp plot.cpp controller_trust.cpp simulate.cpp
  DEPS empcc_pipeline empcc_family)
