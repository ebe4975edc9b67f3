empcc_layer(crane
  SOURCES crane_file.cpp model.cpp predict.cpp qp.cpp alpha.cpp sim.cpp plant.cpp hoist.cpp zv.cpp zv_loop.cpp schedule.cpp schedule_curve.cpp scenario.cpp kept_fields.cpp
  DEPS empcc_reference
  PRIVATE_DEPS PkgConfig::IPOPT nlohmann_json::nlohmann_json)
