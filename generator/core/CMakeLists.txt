empcc_layer(core
  SOURCES problem.cpp oracle.cpp tolerances.cpp gnuplot.cpp
  DEPS Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
