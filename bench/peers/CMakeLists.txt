# Standalone build of the ITK detection peer (bench/peers/itk_segment.cpp), for
# the benchmarks only: NOT part of the main TomoDEM build, so ITK stays out of
# the build and test path (TOOLCHAIN.md). bench/peers/build_itk_peer.sh drives it.
# Only the ITK modules the peer uses, so configure and compile stay short.
cmake_minimum_required(VERSION 3.16)
# C too: Debian's ITK config probes HDF5, whose finder try-compiles C
project(tomodem_itk_peer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -O2, not -O3: the template-heavy ITK headers compile noticeably faster
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
find_package(ITK REQUIRED COMPONENTS
  ITKCommon
  ITKIOImageBase
  ITKIOTIFF
  ITKImageFilterBase
  ITKImageGrid
  ITKImageIntensity
  ITKSmoothing
  ITKThresholding
  ITKMathematicalMorphology
  ITKBinaryMathematicalMorphology
  ITKLabelMap
  ITKDistanceMap
  ITKConnectedComponents
  ITKWatersheds)
include(${ITK_USE_FILE})
add_executable(itk_segment itk_segment.cpp)
target_link_libraries(itk_segment PRIVATE ${ITK_LIBRARIES})
install(TARGETS itk_segment RUNTIME DESTINATION bin)
