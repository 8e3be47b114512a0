#Localization from motion capture : rigid - body fits and the pose history.Uses core / only.
add_library(stepmap_localize rigid_body.cpp pose_history.cpp)
    target_link_libraries(stepmap_localize PUBLIC stepmap_core)
