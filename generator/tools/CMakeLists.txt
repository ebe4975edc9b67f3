include(plant_wasm.cmake)
empcc_layer(tools
  SOURCES native.cpp controller_dir.cpp verify.cpp plot.cpp controller_trust.cpp simulate.cpp console.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/plant_wasm.cpp
  DEPS empcc_pipeline empcc_family
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
