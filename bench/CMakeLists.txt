# Google Benchmark programs: one executable per file, compared side by side by
# scripts/run-bench (`make bench`).
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sert_experiments benchmark::benchmark sert_warnings)
  target_compile_definitions(${name} PRIVATE SERT_MAPS_DIR="${PROJECT_SOURCE_DIR}/maps"
                                             SERT_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  sert_precompile(${name} GROUP programs)
endforeach()
