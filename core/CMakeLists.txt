add_library(stepmap_core
  blobs.cpp
  c3d.cpp
  c3d_write.cpp
  atomic_file.cpp
  map_picture.cpp
  colour_classes.cpp
  calibration_file.cpp
  camera.cpp
  depth_image.cpp
  depth_rays.cpp
  file_checks.cpp
  floor_mosaic.cpp
  frame_checks.cpp
  grid_spec.cpp
  height_map.cpp
  image_io.cpp
  kinematics.cpp
  occupancy_grid.cpp
  mocap.cpp
  mocap_body.cpp
  point_cloud.cpp
  pose.cpp
  robot_body.cpp
  recording.cpp
  robot_model.cpp)
target_link_libraries(stepmap_core PUBLIC stepmap_base Eigen3::Eigen
                      PRIVATE opencv_core opencv_imgproc opencv_imgcodecs yaml-cpp)
