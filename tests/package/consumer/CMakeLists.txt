# An outside project that uses pzt only through its installed CMake package
# (tests/package/check.sh configures it with CMAKE_PREFIX_PATH at an installed prefix).
cmake_minimum_required(VERSION 3.18)
project(pzt_consumer LANGUAGES CXX)

# check.sh also asks for a version the package does not promise, which must fail.
set(PZT_WANTED_VERSION 0.1 CACHE STRING "the pzt version this project asks for")
find_package(pzt ${PZT_WANTED_VERSION} REQUIRED)

add_executable(pzt_consumer main.cpp)
target_link_libraries(pzt_consumer PRIVATE pzt::core pzt::identify pzt::tune pzt::thesis pzt::exporter)
target_compile_definitions(pzt_consumer PRIVATE PZT_INSTALLED_EXECUTABLE="${PZT_EXECUTABLE}")
