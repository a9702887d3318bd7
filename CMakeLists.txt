# The native core of pa10ctl (pa10ctl.native._core): the shipped controller steps and the
# simulation loop, compiled against the Pinocchio that the `pin` wheel ships (libpinocchio on the
# package index). Built by scikit-build-core from pyproject.toml (`pip install -e .`).
cmake_minimum_required(VERSION 3.18...3.30)
project(pa10ctl_native LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -O2: the fixed-size Eigen algebra of the control laws wants inlining (nanobind's default for
# modules is -Os); -O3 compiles longer for nothing measurable here
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)

# nanobind's CMake package, from the nanobind build requirement
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
find_package(nanobind CONFIG REQUIRED)

# the cmeel prefixes (libpinocchio, cmeel-eigen, cmeel-boost, ...) of the build environment
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
  OUTPUT_VARIABLE CMEEL_PREFIX_PATH OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
string(REPLACE ":" ";" CMEEL_PREFIX_PATH "${CMEEL_PREFIX_PATH}")
list(APPEND CMAKE_PREFIX_PATH ${CMEEL_PREFIX_PATH})

# Pinocchio, as the `pin` wheel ships it (libpinocchio). Its CMake config would pull in every
# optional dependency of the library (urdfdom headers, coal, OpenMP), none of which the algorithms
# used here need; the imported target below is built from that config instead: the same include
# directories, library and compile definitions (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION makes the
# algorithms resolve to the library's explicit instantiations, the Boost MPL/Fusion limits match
# the variant sizes the library was compiled with). The definitions are checked against the
# config file, so a libpinocchio that changes them stops the build here instead of mismatching.
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_path(PINOCCHIO_INCLUDE_DIR pinocchio/config.hpp PATHS ${CMEEL_PREFIX_PATH}
          PATH_SUFFIXES include REQUIRED NO_DEFAULT_PATH)
find_library(PINOCCHIO_DEFAULT_LIBRARY pinocchio_default PATHS ${CMEEL_PREFIX_PATH}
             PATH_SUFFIXES lib REQUIRED NO_DEFAULT_PATH)
find_file(PINOCCHIO_TARGETS_FILE pinocchioTargets.cmake PATHS ${CMEEL_PREFIX_PATH}
          PATH_SUFFIXES lib/cmake/pinocchio REQUIRED NO_DEFAULT_PATH)
get_filename_component(PINOCCHIO_LIBRARY_DIR "${PINOCCHIO_DEFAULT_LIBRARY}" DIRECTORY)
find_library(BOOST_SERIALIZATION_LIBRARY boost_serialization PATHS "${PINOCCHIO_LIBRARY_DIR}"
             REQUIRED NO_DEFAULT_PATH)
set(PA10CTL_PINOCCHIO_DEFINITIONS
    PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
    BOOST_MPL_LIMIT_LIST_SIZE=30
    BOOST_MPL_LIMIT_VECTOR_SIZE=30
    BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
    BOOST_FUSION_INVOKE_MAX_ARITY=12)
file(READ "${PINOCCHIO_TARGETS_FILE}" _pinocchio_targets)
foreach(_def IN LISTS PA10CTL_PINOCCHIO_DEFINITIONS)
  string(FIND "${_pinocchio_targets}" "${_def}" _found)
  if(_found EQUAL -1)
    message(FATAL_ERROR "libpinocchio's CMake config no longer declares ${_def}: "
                        "update PA10CTL_PINOCCHIO_DEFINITIONS from ${PINOCCHIO_TARGETS_FILE}")
  endif()
endforeach()
file(STRINGS "${PINOCCHIO_INCLUDE_DIR}/pinocchio/config.hpp" _pinocchio_version
     REGEX "define PINOCCHIO_VERSION \"")
message(STATUS "pa10ctl native core: ${_pinocchio_version} in ${PINOCCHIO_INCLUDE_DIR}, "
               "Eigen ${Eigen3_VERSION}")
add_library(pa10ctl_pinocchio INTERFACE)
target_include_directories(pa10ctl_pinocchio SYSTEM INTERFACE "${PINOCCHIO_INCLUDE_DIR}")
target_compile_definitions(pa10ctl_pinocchio INTERFACE ${PA10CTL_PINOCCHIO_DEFINITIONS})
target_link_libraries(pa10ctl_pinocchio INTERFACE Eigen3::Eigen "${PINOCCHIO_DEFAULT_LIBRARY}"
                      "${BOOST_SERIALIZATION_LIBRARY}")

# The core: one header per concept in pa10ctl/native/include/pa10ctl/ (the laws, the plant, the
# loop; inline), the bindings per concept in pa10ctl/native/bindings/ (module.cpp defines the
# module, each expose-*.cpp one concept's classes and functions).
set(PA10CTL_BINDINGS_CONTROLLERS pa10ctl/native/bindings/expose-controllers.cpp)
set(PA10CTL_BINDINGS_REST
    pa10ctl/native/bindings/module.cpp
    pa10ctl/native/bindings/expose-model.cpp
    pa10ctl/native/bindings/expose-references.cpp
    pa10ctl/native/bindings/expose-bench.cpp
    pa10ctl/native/bindings/expose-simulation.cpp)
nanobind_add_module(_core NB_STATIC NOMINSIZE ${PA10CTL_BINDINGS_CONTROLLERS}
                    ${PA10CTL_BINDINGS_REST})
target_include_directories(_core PRIVATE pa10ctl/native/include)
# Compiled as two translation units, one per core of a 2-core machine: the controllers (the
# heaviest file) and the rest. Each file also compiles alone (-DPA10CTL_UNITY_BUILD=OFF), but every
# translation unit parses Pinocchio, Eigen and nanobind again (~10 s of CPU each), so six of them
# cost ~45 s more CPU than one; two groups keep the parallel build without that.
option(PA10CTL_UNITY_BUILD "compile the bindings files in two groups" ON)
if(PA10CTL_UNITY_BUILD)
  set_source_files_properties(${PA10CTL_BINDINGS_CONTROLLERS} PROPERTIES UNITY_GROUP controllers)
  set_source_files_properties(${PA10CTL_BINDINGS_REST} PROPERTIES UNITY_GROUP rest)
  set_target_properties(_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
endif()
target_link_libraries(_core PRIVATE pa10ctl_pinocchio)
# -ffp-contract=off: no fused multiply-add unless written, so the compiled laws round the same way
# on every processor (GCC fuses a * b + c by default where the processor has FMA, e.g. arm64)
target_compile_options(_core PRIVATE -Wall -Wextra -Wno-unused-parameter -ffp-contract=off)
# Installed next to pa10ctl in site-packages: libpinocchio and Boost live in cmeel.prefix/lib
# there (the same copy the `pinocchio` module loads, which pa10ctl.native imports first).
set_target_properties(_core PROPERTIES
  INSTALL_RPATH "$ORIGIN/../../cmeel.prefix/lib"
  BUILD_WITH_INSTALL_RPATH ON)
install(TARGETS _core LIBRARY DESTINATION pa10ctl/native)
