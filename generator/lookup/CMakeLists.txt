empcc_layer(lookup
  SOURCES merge.cpp tree.cpp
  DEPS empcc_engine)
