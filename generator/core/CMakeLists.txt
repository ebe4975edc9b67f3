empcc_layer(core
  SOURCES error.cpp problem.cpp json_input.cpp oracle.cpp tolerances.cpp gnuplot.cpp files.cpp text.cpp sampling.cpp
  DEPS Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
