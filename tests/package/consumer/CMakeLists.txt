# A project outside Stabilis that uses the installed package (tests/package/run_consumer.cmake).
cmake_minimum_required(VERSION 3.25)
project(StabilisConsumer LANGUAGES CXX)
find_package(Stabilis 0.1 REQUIRED)

# The embedded side: header-only runtime, no exceptions, no RTTI, C++17.
add_executable(consumer_runtime runtime_main.cpp)
target_link_libraries(consumer_runtime PRIVATE Stabilis::runtime)
target_compile_options(consumer_runtime PRIVATE -fno-exceptions -fno-rtti)
set_target_properties(consumer_runtime PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)

# The desktop side: the core library.
add_executable(consumer_core core_main.cpp)
target_link_libraries(consumer_core PRIVATE Stabilis::core)
set_target_properties(consumer_core PROPERTIES CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON)

# Every installed header on its own (run_consumer.cmake writes one source per header).
if(HEADER_DIR)
  file(GLOB header_sources ${HEADER_DIR}/*.cpp)
  add_library(consumer_headers OBJECT ${header_sources})
  target_link_libraries(consumer_headers PRIVATE Stabilis::core)
  set_target_properties(consumer_headers PROPERTIES CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON)
endif()
