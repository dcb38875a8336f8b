# The remote robot and its world in Bullet (double precision: Debian's *-float64 libs): one
# implementation of RemoteRobot (the `bullet` backend). Its node is teleoperator/remote_node, the
# process (main, the table of backends) teleoperator/remote_app.
find_library(TP_BULLET_DYNAMICS BulletDynamics-float64 REQUIRED)
find_library(TP_BULLET_COLLISION BulletCollision-float64 REQUIRED)
find_library(TP_BULLET_LINEARMATH LinearMath-float64 REQUIRED)
find_path(TP_BULLET_INCLUDE btBulletDynamicsCommon.h PATH_SUFFIXES bullet REQUIRED)
add_library(tp_bullet64 INTERFACE)
target_include_directories(tp_bullet64 SYSTEM INTERFACE ${TP_BULLET_INCLUDE})
target_compile_definitions(tp_bullet64 INTERFACE BT_USE_DOUBLE_PRECISION)
target_link_libraries(tp_bullet64 INTERFACE ${TP_BULLET_DYNAMICS} ${TP_BULLET_COLLISION} ${TP_BULLET_LINEARMATH})

# The scene (YAML + meshes read with assimp), without Bullet: tp-hmd-view draws the same meshes.
add_library(tp_remote_scene scene.cpp world.cpp)
add_library(tp::remote_scene ALIAS tp_remote_scene)
target_include_directories(tp_remote_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_remote_scene PUBLIC tp::remote_model tp::runtime Eigen3::Eigen PRIVATE assimp::assimp)

add_library(tp_remote_sim remote_sim.cpp)
add_library(tp::remote_sim ALIAS tp_remote_sim)
target_include_directories(tp_remote_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_remote_sim PUBLIC tp::remote_scene tp::remote_model tp::runtime tp::geometry
  PRIVATE tp_bullet64)

tp_add_gtest(remote_sim_test
  SOURCES test/scene_test.cpp test/remote_sim_test.cpp
  LIBS tp::remote_sim
  TIMEOUT 300)
