file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(app_srcs)
  add_executable(sert ${app_srcs})
  target_link_libraries(sert PRIVATE sert_experiments sert_viz CLI11::CLI11 sert_warnings)
  sert_precompile(sert <CLI/CLI.hpp>)
  # Every command file emitted CLI11's 2100 functions, nlohmann-json's parser and fmt again:
  # 11 files, 144 CPU-s at -O3; as one, 32 s.
  sert_unity(sert)
endif()
