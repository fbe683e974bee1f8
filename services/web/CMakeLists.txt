tentacle_cc_binary(NAME tentacle-web SRCS web_main.cc DEPS tentacle::app tentacle::web tentacle::topic_catalog
  tentacle::recording)

# The files served by default (<bin>/../share/tentacle-web), in the build tree as installed.
# Until the dashboard's files are bundled there, a placeholder page.
set(TENTACLE_WEB_SHARE_DIR ${CMAKE_BINARY_DIR}/share/tentacle-web CACHE INTERNAL
    "tentacle-web's default --assets folder in the build tree")
add_custom_command(OUTPUT ${TENTACLE_WEB_SHARE_DIR}/index.html
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/placeholder/index.html
          ${TENTACLE_WEB_SHARE_DIR}/index.html
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/placeholder/index.html
  COMMENT "tentacle-web's placeholder page")
add_custom_target(tentacle_web_placeholder ALL DEPENDS ${TENTACLE_WEB_SHARE_DIR}/index.html)
add_dependencies(tentacle-web tentacle_web_placeholder)
install(FILES placeholder/index.html DESTINATION share/tentacle-web)
