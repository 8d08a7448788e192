# Runs inside `cmake --install` (deploy/CMakeLists.txt): fills in the unit and env-file
# templates with the prefix of this install (CMAKE_INSTALL_PREFIX is --prefix here) and
# installs them; file(INSTALL) honours DESTDIR and writes the install manifest.
set(PKM_BINDIR "${CMAKE_INSTALL_PREFIX}/${PKM_BINDIR_REL}")
file(REMOVE_RECURSE "${PKM_WORK_DIR}")
set(units)
foreach(t IN LISTS PKM_UNIT_TEMPLATES)
  get_filename_component(name "${t}" NAME_WLE)
  configure_file("${t}" "${PKM_WORK_DIR}/units/${name}" @ONLY)
  list(APPEND units "${PKM_WORK_DIR}/units/${name}")
endforeach()
file(INSTALL ${units} DESTINATION "${CMAKE_INSTALL_PREFIX}/${PKM_UNITDIR_REL}"
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)

# The site's files: installed where absent; where the site has changed them, kept, with the new
# version beside them as NAME.new.
configure_file("${PKM_ENV_TEMPLATE}" "${PKM_WORK_DIR}/pkm.env" @ONLY)
configure_file("${PKM_RIG_CONFIG_SRC}" "${PKM_WORK_DIR}/config.yaml" COPYONLY)
foreach(f pkm.env config.yaml)
  set(dest "$ENV{DESTDIR}${PKM_CONFDIR}/${f}")
  set(name "${f}")
  if(EXISTS "${dest}")
    file(SHA256 "${dest}" old)
    file(SHA256 "${PKM_WORK_DIR}/${f}" new)
    if(NOT old STREQUAL new)
      set(name "${f}.new")
      message(STATUS "Keeping ${dest} (changed here); the installed version is ${f}.new")
    endif()
  endif()
  file(INSTALL "${PKM_WORK_DIR}/${f}" DESTINATION "${PKM_CONFDIR}" RENAME "${name}"
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
endforeach()
