# Install rules: the rig's binaries, /etc/pkm and the systemd units.
#   cmake --install build                          # /usr/local/bin, /etc/pkm, /usr/local/lib/systemd/system
#   cmake --install build --prefix /opt/pkm        # the units then start /opt/pkm/bin/...
#   DESTDIR=/tmp/root cmake --install build        # a staging root (packages, images, the test)
# The configuration goes to PKM_INSTALL_CONFDIR (an absolute path, /etc/pkm by default, whatever
# the prefix: the units and the env file name it). The units and the env file are templates
# (@PKM_BINDIR@, @PKM_CONFDIR@) filled in at install time, so that they name the prefix given to
# cmake --install, not the one configured.
include(GNUInstallDirs)
set(PKM_INSTALL_CONFDIR "/etc/pkm" CACHE PATH "Absolute directory of pkm's configuration")
set(PKM_INSTALL_UNITDIR "lib/systemd/system" CACHE STRING
    "systemd unit directory, relative to the prefix (systemd reads /usr/local/lib/systemd/system)")

install(TARGETS pkm pkm-sim-gateway pkm-drive-gateway pkm-drive-emulator pkm-estimator
                pkm-controller pkm-supervisor
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS scripts/pkm-discovery-server scripts/pkm-demo-circle
        DESTINATION ${CMAKE_INSTALL_BINDIR})

# /etc/pkm: the QoS profiles and both mechanism configs under their own names; config.yaml (the
# rig's config, what the units pass as --config: a copy of hkust-rig-can.yaml) and pkm.env (the
# units' environment) are the site's files, so install-units.cmake never overwrites them.
install(FILES dds/pkm-profiles.xml dds/pkm-discovery-server.xml config/hkust-rig.yaml config/hkust-rig-can.yaml
        DESTINATION ${PKM_INSTALL_CONFDIR})
# systemd-sysusers creates the units' `pkm` user from this (the install does not run it).
install(FILES systemd/pkm.sysusers DESTINATION lib/sysusers.d
        RENAME pkm.conf)

set(PKM_UNIT_TEMPLATES
    pkm-gateway.service pkm-sim-gateway.service pkm-estimator.service pkm-controller.service
    pkm-supervisor.service pkm-discovery.service pkm.target)
list(TRANSFORM PKM_UNIT_TEMPLATES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/systemd/")
list(TRANSFORM PKM_UNIT_TEMPLATES APPEND ".in")
install(CODE "
  set(PKM_UNIT_TEMPLATES \"${PKM_UNIT_TEMPLATES}\")
  set(PKM_ENV_TEMPLATE \"${CMAKE_CURRENT_SOURCE_DIR}/config/pkm.env.in\")
  set(PKM_RIG_CONFIG_SRC \"${CMAKE_CURRENT_SOURCE_DIR}/config/hkust-rig-can.yaml\")
  set(PKM_WORK_DIR \"${CMAKE_CURRENT_BINARY_DIR}/install-units\")
  set(PKM_BINDIR_REL \"${CMAKE_INSTALL_BINDIR}\")
  set(PKM_CONFDIR \"${PKM_INSTALL_CONFDIR}\")
  set(PKM_UNITDIR_REL \"${PKM_INSTALL_UNITDIR}\")
  include(\"${CMAKE_CURRENT_SOURCE_DIR}/systemd/install-units.cmake\")
")
