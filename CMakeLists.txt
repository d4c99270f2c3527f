# The compiled core of uavplan: the hot kernels as one extension module, uavplan._core, built
# ahead of time by scikit-build-core (pip install .) so that no command compiles anything.
cmake_minimum_required(VERSION 3.18...3.31)
project(uavplan_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_core NB_STATIC
  src/core/module.cpp
  src/core/legs.cpp
  src/core/labels.cpp
  src/core/bound.cpp
  src/core/turn_bound.cpp
  src/core/branch.cpp
  src/core/front.cpp
  src/core/adaptive.cpp
  src/core/ga.cpp
  src/core/vns.cpp)
target_include_directories(_core PRIVATE src/core)

# Answers must not depend on the compiler's choices: no fused multiply-adds (gcc contracts them
# by default where the CPU has them) and no fast-math, so every length is the one the reference
# arithmetic gives.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(_core PRIVATE -ffp-contract=off -fno-fast-math -Wall -Wextra)
endif()

# UAVPLAN_SANITIZE=ON: AddressSanitizer and UndefinedBehaviorSanitizer (docs/development.md).
option(UAVPLAN_SANITIZE "build the core with ASan and UBSan" OFF)
if(UAVPLAN_SANITIZE)
  target_compile_options(_core PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(_core PRIVATE -fsanitize=address,undefined)
endif()

install(TARGETS _core LIBRARY DESTINATION uavplan)
