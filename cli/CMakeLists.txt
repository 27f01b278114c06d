add_executable(bumpkit_cli
  main.cpp
  common.cpp
  guard.cpp
  parse_chain.cpp
  scene_options.cpp
  chain.cpp
  cmd_batch.cpp
  cmd_bench.cpp
  cmd_from_height.cpp
  cmd_lut.cpp
  cmd_polar.cpp
  cmd_shade.cpp
  cmd_synth.cpp
)
set_target_properties(bumpkit_cli PROPERTIES OUTPUT_NAME bumpkit)
target_link_libraries(bumpkit_cli PRIVATE bumpkit::bumpkit CLI11::CLI11 bumpkit_warnings)
target_compile_definitions(bumpkit_cli PRIVATE BUMPKIT_BUILD_TYPE="$<IF:$<CONFIG:>,unknown,$<CONFIG>>")
