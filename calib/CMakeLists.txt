# Sensor calibration through OpenCV: intrinsics, floor pose, hand-eye. Uses core/ only.
add_library(stepmap_calib chessboard.cpp camera_calibration.cpp tof_offsets.cpp)
target_link_libraries(stepmap_calib PUBLIC stepmap_core opencv_core
                      PRIVATE opencv_calib3d opencv_imgproc opencv_imgcodecs)
