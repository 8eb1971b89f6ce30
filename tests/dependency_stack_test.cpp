// Every library of the dependency stack compiles, links and does one real thing, so a broken or
// mismatched Debian package shows up here first, named, rather than deep inside a module.
#include <EGL/egl.h>
#include <assimp/version.h>
#include <btBulletDynamicsCommon.h>
#include <gtest/gtest.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace meshgrasp {
namespace {

TEST(DependencyStackTest, BulletDoublePrecisionDropsASphere) {
  // The headers must agree with the linked library's precision (bullet-float64).
  static_assert(sizeof(btScalar) == sizeof(double), "link bullet-float64 with its defines");
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher(&configuration);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &configuration);
  world.setGravity(btVector3(0, 0, -9.81));
  btSphereShape shape(0.05);
  btVector3 inertia(0, 0, 0);
  shape.calculateLocalInertia(1.0, inertia);
  btDefaultMotionState motion(btTransform(btQuaternion::getIdentity(), btVector3(0, 0, 1)));
  btRigidBody body(btRigidBody::btRigidBodyConstructionInfo(1.0, &motion, &shape, inertia));
  world.addRigidBody(&body);
  for (int i = 0; i < 240; ++i) world.stepSimulation(1.0 / 240.0, 0);
  // Free fall for 1 s: z = 1 - g/2 = -3.9 m (semi-implicit Euler lands within 5 cm of that).
  EXPECT_NEAR(body.getCenterOfMassPosition().z(), 1.0 - 0.5 * 9.81, 0.05);
  world.removeRigidBody(&body);
}

TEST(DependencyStackTest, PclVoxelGridDownsamples) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i = 0; i < 100; ++i) cloud->push_back(pcl::PointXYZ(0.001f * i, 0.0f, 0.0f));
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(0.01f, 0.01f, 0.01f);
  pcl::PointCloud<pcl::PointXYZ> out;
  grid.filter(out);
  // 0..99 mm in 10 mm voxels: 10 voxels (11 if a boundary point falls in its own voxel).
  EXPECT_GE(out.size(), 10u);
  EXPECT_LE(out.size(), 11u);
}

TEST(DependencyStackTest, OpenCvEncodesAndDecodes16BitPng) {
  cv::Mat depth(4, 4, CV_16UC1, cv::Scalar(1234));
  std::vector<uchar> png;
  ASSERT_TRUE(cv::imencode(".png", depth, png));
  const cv::Mat back = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(back.at<uint16_t>(2, 2), 1234);
}

TEST(DependencyStackTest, EglLibraryAnswers) {
  // Only the client library here; the renderer's own tests create real contexts.
  const char* extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  ASSERT_NE(extensions, nullptr) << "EGL 1.5 client extensions not available";
  EXPECT_NE(std::string(extensions).find("EGL_EXT_platform_base"), std::string::npos);
}

TEST(DependencyStackTest, AssimpReportsItsVersion) { EXPECT_GE(aiGetVersionMajor(), 5u); }

}  // namespace
}  // namespace meshgrasp
