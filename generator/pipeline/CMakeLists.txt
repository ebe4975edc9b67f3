empcc_layer(pipeline
  SOURCES pipeline.cpp levels.cpp
  DEPS empcc_crane empcc_emit empcc_engine empcc_reference)
