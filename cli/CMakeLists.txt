# Everything but main() is an object library, so the fuzz harnesses can link
# the real command-line parsing (fuzz/).
add_library(bumpkit_cli_objects OBJECT
  common.cpp
  guard.cpp
  manifest.cpp
  parse_chain.cpp
  scene_options.cpp
  chain.cpp
  batch_plan.cpp
  batch_report.cpp
  batch_scheduler.cpp
  cmd_batch.cpp
  cmd_bench.cpp
  cmd_blend.cpp
  cmd_compare.cpp
  cmd_convert.cpp
  cmd_from_height.cpp
  cmd_lut.cpp
  cmd_mip.cpp
  cmd_encode.cpp
  cmd_polar.cpp
  cmd_shade.cpp
  cmd_synth.cpp
  cmd_to_height.cpp
  cmd_validate.cpp
  stage_key.cpp
)
target_link_libraries(bumpkit_cli_objects PUBLIC bumpkit::bumpkit CLI11::CLI11 bumpkit_warnings)
target_include_directories(bumpkit_cli_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# from-height streams through the library's internal row interfaces (src/height_stream*.hpp).
target_include_directories(bumpkit_cli_objects PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(bumpkit_cli_objects PUBLIC BUMPKIT_BUILD_TYPE="$<IF:$<CONFIG:>,unknown,$<CONFIG>>")

add_executable(bumpkit_cli main.cpp)
set_target_properties(bumpkit_cli PROPERTIES OUTPUT_NAME bumpkit)
target_link_libraries(bumpkit_cli PRIVATE bumpkit_cli_objects)
# With a shared libbumpkit the installed tool finds it next door (../lib).
get_target_property(bumpkit_library_type bumpkit TYPE)
if(bumpkit_library_type STREQUAL "SHARED_LIBRARY")
  set_target_properties(bumpkit_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()
