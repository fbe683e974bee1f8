tentacle_cc_binary(NAME tentacle-web SRCS web_main.cc dashboard_feed.cc
  DEPS tentacle::app tentacle::web tentacle::topic_catalog tentacle::recording tentacle::dashboard
       tentacle::replay tentacle::mcap tentacle::monitor tentacle::detection_settings
       tentacle::config)

# The dashboard's files, served by default from <bin>/../share/tentacle-web: the page of www/
# and uPlot from npm (deploy/npm/package-lock.json pins it), bundled at build time so that the
# page works with no internet.
set(TENTACLE_WEB_SHARE_DIR ${CMAKE_BINARY_DIR}/share/tentacle-web CACHE INTERNAL
    "tentacle-web's default --assets folder in the build tree")
set(web_pages index.html dashboard.js dashboard.css)
set(web_outputs)
foreach(page ${web_pages})
  add_custom_command(OUTPUT ${TENTACLE_WEB_SHARE_DIR}/${page}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/www/${page}
            ${TENTACLE_WEB_SHARE_DIR}/${page}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/www/${page}
    COMMENT "tentacle-web: ${page}")
  list(APPEND web_outputs ${TENTACLE_WEB_SHARE_DIR}/${page})
endforeach()
set(uplot_dist ${TENTACLE_NPM_DIR}/node_modules/uplot/dist)
add_custom_command(
  OUTPUT ${TENTACLE_WEB_SHARE_DIR}/uPlot.iife.min.js ${TENTACLE_WEB_SHARE_DIR}/uPlot.min.css
  COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/npm-install.sh ${TENTACLE_NPM_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy ${uplot_dist}/uPlot.iife.min.js ${uplot_dist}/uPlot.min.css
          ${TENTACLE_WEB_SHARE_DIR}/
  DEPENDS ${PROJECT_SOURCE_DIR}/deploy/npm/package-lock.json
          ${PROJECT_SOURCE_DIR}/deploy/npm-install.sh
  COMMENT "tentacle-web: uPlot from npm"
  VERBATIM)
list(APPEND web_outputs ${TENTACLE_WEB_SHARE_DIR}/uPlot.iife.min.js
  ${TENTACLE_WEB_SHARE_DIR}/uPlot.min.css)
add_custom_target(tentacle_web_assets ALL DEPENDS ${web_outputs})
add_dependencies(tentacle-web tentacle_web_assets)
install(DIRECTORY ${TENTACLE_WEB_SHARE_DIR}/ DESTINATION share/tentacle-web)
