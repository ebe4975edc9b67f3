# The browser console's plant (targets/wasm/plant.cpp with the crane layer's model, plant, hoist
# drive, ZV and alpha(l)) compiled to WebAssembly by clang for wasm32-wasi (Debian's wasi-libc and libc++ for
# wasm32), then embedded in the tools library: empcc console writes it into every page.
find_program(EMPCC_WASM_CXX NAMES clang++ clang++-14 REQUIRED)
get_target_property(eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(src ${PROJECT_SOURCE_DIR})
set(plant_sources ${src}/targets/wasm/plant.cpp ${src}/generator/crane/model.cpp ${src}/generator/crane/plant.cpp
    ${src}/generator/crane/zv_loop.cpp ${src}/generator/crane/zv.cpp ${src}/generator/crane/hoist.cpp
    ${src}/generator/crane/schedule_curve.cpp)
set(plant_headers ${src}/generator/crane/sim.hpp ${src}/generator/crane/model.hpp ${src}/generator/crane/zv.hpp
    ${src}/generator/crane/crane_file.hpp ${src}/generator/crane/hoist.hpp ${src}/generator/crane/schedule.hpp
    ${src}/generator/core/problem.hpp ${src}/generator/core/error.hpp)
set(plant_exports plant_io plant_rows plant_reset plant_reset_hoist plant_hoist plant_rope plant_theta plant_hold
    plant_final_row zv_reset zv_force zv_reset_hoist zv_force_rope alpha_schedule_buffer alpha_schedule_build
    alpha_schedule_at)
list(TRANSFORM plant_exports PREPEND "-Wl,--export=")
set(plant_wasm ${CMAKE_CURRENT_BINARY_DIR}/empcc_plant.wasm)
add_custom_command(OUTPUT ${plant_wasm}
  COMMAND ${EMPCC_WASM_CXX} --target=wasm32-wasi -mexec-model=reactor -std=c++17 -O2 -fno-exceptions -fno-rtti
          -DEIGEN_NO_DEBUG -Wall -Wextra -Wpedantic -Werror -I${eigen_include} -I${src}/generator -Wl,--strip-all
          ${plant_exports} ${plant_sources} -o ${plant_wasm}
  DEPENDS ${plant_sources} ${plant_headers}
  COMMENT "WebAssembly plant of the browser console"
  VERBATIM)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/plant_wasm.cpp
  COMMAND ${CMAKE_COMMAND} -DIN=${plant_wasm} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/plant_wasm.cpp
          -DNAME=empcc_plant_wasm -P ${src}/cmake/embed_binary.cmake
  DEPENDS ${plant_wasm} ${src}/cmake/embed_binary.cmake
  VERBATIM)
