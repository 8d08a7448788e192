add_library(pkm_sim src/drive_model.cpp src/encoder_model.cpp src/plant.cpp src/mujoco_plant.cpp)
add_library(pkm::sim ALIAS pkm_sim)
target_include_directories(pkm_sim PUBLIC include)
target_link_libraries(pkm_sim PUBLIC pkm::dynamics pkm::kinematics pkm::model Eigen3::Eigen
                              PRIVATE pkm_mujoco pkm_warnings)
