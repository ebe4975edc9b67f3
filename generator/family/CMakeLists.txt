empcc_layer(family
  SOURCES schedule.cpp family.cpp
  DEPS empcc_explore empcc_tools)
