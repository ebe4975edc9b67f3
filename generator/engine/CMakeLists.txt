empcc_layer(engine
  SOURCES mpqp.cpp explorer.cpp kkt_precise.cpp coverage_certificate.cpp sampled_check.cpp partition_io.cpp partition_read.cpp
  DEPS empcc_numerics
  PRIVATE_DEPS Boost::boost nlohmann_json::nlohmann_json)
