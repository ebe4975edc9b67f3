empcc_layer(crane
  SOURCES model.cpp predict.cpp qp.cpp alpha.cpp sim.cpp zv.cpp scenario.cpp kept_fields.cpp
  DEPS empcc_reference
  PRIVATE_DEPS PkgConfig::IPOPT nlohmann_json::nlohmann_json)
