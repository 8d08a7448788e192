# One folder per process; each main is thin.
add_subdirectory(common)
add_subdirectory(gateway)
add_subdirectory(sim-gateway)
add_subdirectory(drive-gateway)
add_subdirectory(drive-emulator)
add_subdirectory(estimator)
add_subdirectory(controller)
add_subdirectory(supervisor)
add_subdirectory(stack_client)
add_subdirectory(atlas_report)
add_subdirectory(pkm)

# What the main job (deploy/scripts/run-main.sh) runs: the services and the `pkm` command line,
# without the tests and benchmarks that a plain `ninja` also builds.
add_custom_target(pkm_main_job)
add_dependencies(pkm_main_job pkm pkm-sim-gateway pkm-drive-gateway pkm-drive-emulator
                 pkm-estimator pkm-controller pkm-supervisor)
