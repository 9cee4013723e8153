// Times Pinocchio's CRBA and ABA in C++ (no Python in the loop) on the kinematic tree that
// scripts/check_pinocchio.py loaded from our exported URDF and wrote out joint by joint.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s tree.txt\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1]);
  pinocchio::Model model;
  std::string type;
  int parent;
  double tx, ty, tz, m, cx, cy, cz, ixx, ixy, ixz, iyy, iyz, izz;
  int k = 0;
  while (in >> type >> parent >> tx >> ty >> tz >> m >> cx >> cy >> cz >> ixx >> ixy >> ixz >> iyy >> iyz >> izz) {
    pinocchio::SE3 placement(Eigen::Matrix3d::Identity(), Eigen::Vector3d(tx, ty, tz));
    std::string name = "j" + std::to_string(k++);
    pinocchio::JointIndex id;
    if (type == "FF") id = model.addJoint(parent, pinocchio::JointModelFreeFlyer(), placement, name);
    else if (type == "RY") id = model.addJoint(parent, pinocchio::JointModelRY(), placement, name);
    else if (type == "RZ") id = model.addJoint(parent, pinocchio::JointModelRZ(), placement, name);
    else { std::fprintf(stderr, "unknown joint type %s\n", type.c_str()); return 2; }
    Eigen::Matrix3d I;
    I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    model.appendBodyToJoint(id, pinocchio::Inertia(m, Eigen::Vector3d(cx, cy, cz), I), pinocchio::SE3::Identity());
  }
  model.gravity.setZero();
  pinocchio::Data data(model);
  Eigen::VectorXd q = pinocchio::randomConfiguration(model, -Eigen::VectorXd::Ones(model.nq), Eigen::VectorXd::Ones(model.nq));
  Eigen::VectorXd v = Eigen::VectorXd::Random(model.nv), tau = Eigen::VectorXd::Random(model.nv);
  const int reps = 200000;
  auto time = [&](auto f) {
    std::vector<double> med;
    for (int r = 0; r < 11; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < reps; ++i) f();
      auto t1 = std::chrono::steady_clock::now();
      med.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / reps);
    }
    std::sort(med.begin(), med.end());
    return med[med.size() / 2];
  };
  double crba = time([&] { pinocchio::crba(model, data, q); asm volatile("" ::: "memory"); });
  double aba = time([&] { pinocchio::aba(model, data, q, v, tau); asm volatile("" ::: "memory"); });
  std::printf("{\"nv\": %d, \"m00\": %.12g, \"crba_ns\": %.1f, \"aba_ns\": %.1f}\n", int(model.nv), data.M(0, 0), crba, aba);
  return 0;
}
