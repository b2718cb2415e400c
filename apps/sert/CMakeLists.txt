file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(sert ${app_srcs})
target_link_libraries(sert PRIVATE sert_experiments CLI11::CLI11 sert_warnings)
