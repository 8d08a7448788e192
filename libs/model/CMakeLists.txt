add_library(pkm_model src/mechanism.cpp src/joint_names.cpp src/config_loader.cpp
            src/workspace_check.cpp)
add_library(pkm::model ALIAS pkm_model)
target_include_directories(pkm_model PUBLIC include)
target_link_libraries(pkm_model PUBLIC Eigen3::Eigen yaml-cpp PRIVATE pkm_warnings)
