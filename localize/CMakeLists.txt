# Localization: mocap rigid-body fits and the pose history; a head camera's clock offset and its
# mounting from its own frames; the overhead camera's head markers and the feet from the leg
# chain; a recording's sensor frame by frame, where it was and the robot's body. Uses core/ only.
find_package(Threads REQUIRED)
add_library(stepmap_localize rigid_body.cpp pose_history.cpp clock_offset.cpp mounting.cpp
            overhead.cpp sensor_frames.cpp)
target_link_libraries(stepmap_localize PUBLIC stepmap_core PRIVATE yaml-cpp Threads::Threads)
