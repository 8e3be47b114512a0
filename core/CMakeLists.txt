add_library(stepmap_core
  camera.cpp
  floor_mosaic.cpp
  frame_checks.cpp
  grid_spec.cpp
  image_io.cpp
  pose.cpp)
target_link_libraries(stepmap_core PUBLIC stepmap_options Eigen3::Eigen
                      PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
