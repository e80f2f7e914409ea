# The pzt command-line program; one file per subcommand, registered in main.cpp.
add_executable(pzt
  main.cpp
  actions.cpp
  loop_options.cpp
  plot.cpp
  cmd_simulate.cpp
  cmd_reproduce.cpp
  cmd_export.cpp
)
target_link_libraries(pzt PRIVATE pzt::core pzt::exporter CLI11::CLI11 pzt_warnings)
