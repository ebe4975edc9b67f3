empcc_layer(tools
  SOURCES native.cpp verify.cpp plot.cpp
  DEPS empcc_pipeline
  PRIVATE_DEPS ${CMAKE_DL_LIBS})
