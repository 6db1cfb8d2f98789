add_executable(rsd main.cc data_command.cc)
target_compile_definitions(rsd PRIVATE RSD_VERSION="${PROJECT_VERSION}")
target_link_libraries(rsd PRIVATE rsd::core rsd::data rsd::risk CLI11::CLI11 rsd_warnings)
