#include "vgt/config.hpp"
#include "vgt/elements/double_octahedral_module.hpp"
#include <gtest/gtest.h>
#include <iostream>
using namespace vgt;
TEST(Smoke, Sers) {
  auto m = loadManipulator("sers-8dof");
  JointVector phi;
  ASSERT_EQ(m->realToVirtual(*m->startReal, phi), KinematicsStatus::Ok);
  std::cout << phi.transpose() << "\n";
  std::cout << m->chain(VirtualModel::Exact).forward(phi).matrix() << "\n";
}
