# Builds against an *installed* volio, the way a user's project would.
cmake_minimum_required(VERSION 3.20)
project(volio_consumer LANGUAGES CXX)
find_package(volio CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE volio::volio)

find_package(PkgConfig REQUIRED)
pkg_check_modules(VOLIO_PC REQUIRED IMPORTED_TARGET volio)
add_executable(consumer_pc main.cpp)
target_link_libraries(consumer_pc PRIVATE PkgConfig::VOLIO_PC)
