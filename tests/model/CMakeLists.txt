add_executable(test_model test_config_loader.cpp test_joint_names.cpp test_workspace_check.cpp)
target_include_directories(test_model PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
# pkm::kinematics: the independent check of the loader's rank test (G^T of libs/kinematics).
target_link_libraries(test_model PRIVATE pkm::model pkm::kinematics GTest::gtest_main
                      pkm_warnings)
target_compile_definitions(test_model PRIVATE
    PKM_RIG_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig.yaml"
    PKM_RIG_CAN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/hkust-rig-can.yaml"
    PKM_FOUR_CHAIN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/four-chain.yaml"
    PKM_FOUR_CHAIN_CAN_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/four-chain-can.yaml")
pkm_unit_test(test_model)
