empcc_layer(explore
  SOURCES scripts.cpp fidelity.cpp candidates.cpp explore.cpp budget.cpp auto.cpp
  PRIVATE_DEPS nlohmann_json::nlohmann_json
  DEPS empcc_pipeline)
