# pkm::control: trajectories, the kinematic (§4.1), joint-PD (Fig. 9) and computed-torque
# (eq. 15-16) controllers, the torque distribution, and one preallocated control step.
add_library(pkm_control
  src/status.cpp
  src/trajectory.cpp
  src/trajectory_check.cpp
  src/tracking_observer.cpp
  src/state_estimator.cpp
  src/kinematic_controller.cpp
  src/joint_pd_controller.cpp
  src/computed_torque_controller.cpp
  src/null_space_qp.cpp
  src/torque_distribution.cpp
  src/control_step.cpp
  src/stiffness_bandwidth.cpp)
add_library(pkm::control ALIAS pkm_control)
target_include_directories(pkm_control PUBLIC include)
target_link_libraries(pkm_control PUBLIC pkm::dynamics pkm::kinematics pkm::model Eigen3::Eigen
                                  PRIVATE pkm::singularity pkm_warnings)

# pkm::control_config: the `controller:` section reader (YAML), kept out of the math library.
add_library(pkm_control_config src/controller_config_loader.cpp)
add_library(pkm::control_config ALIAS pkm_control_config)
target_include_directories(pkm_control_config PUBLIC include)
target_link_libraries(pkm_control_config PUBLIC pkm::control pkm::model
                                         PRIVATE pkm_warnings)

# pkm::closed_loop: the controller against the simulated plant in one process (pkm track,
# the Fig. 11 reproduction, tracking benchmarks).
add_library(pkm_closed_loop src/closed_loop.cpp)
add_library(pkm::closed_loop ALIAS pkm_closed_loop)
target_include_directories(pkm_closed_loop PUBLIC include)
target_link_libraries(pkm_closed_loop PUBLIC pkm::control pkm::sim pkm::model
                                      PRIVATE pkm_warnings)
