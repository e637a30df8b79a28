# An outside project, as an FEM/MPM developer would write it: nothing from lode's source tree,
# only the installed package found through CMAKE_PREFIX_PATH.
cmake_minimum_required(VERSION 3.16)
project(lode_consumer LANGUAGES C CXX)

# Only the components it links: no OpenMP, Ceres or NLopt is looked for.
find_package(lode 0.1 CONFIG REQUIRED COMPONENTS constitutive capi)

add_executable(lode_consumer_cxx consumer.cpp)
target_link_libraries(lode_consumer_cxx PRIVATE lode::constitutive)

add_executable(lode_consumer_c consumer.c)
target_link_libraries(lode_consumer_c PRIVATE lode::capi)
