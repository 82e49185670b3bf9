// Pinocchio's C++ speed on one URDF, for comparison with `kinodyn bench`.
//
//   pinocchio_bench URDF [--name NAME] [--tool FRAME] [--lock JOINT]...
//                        [--gravity GX,GY,GZ] [--states N] [--batches B]
//                        [--batch-ms T] [--seed S]
//
// Built by scripts/pinocchio-bench.sh against the headers and libraries of
// the `pin` wheel (see docs/PERFORMANCE.md). Not part of kinodyn:
// a measuring tool only.
//
// Loads the URDF (pinocchio::urdf::buildModel, fixed base), locks the
// --lock joints at q = 0 (pinocchio::buildReducedModel), takes the tool
// frame by name (a link first, then a fixed joint, then an operational
// frame; default: the `tool` of the file's <kinodyn> element) and the gravity
// from --gravity or the file's <kinodyn gravity="gx gy gz"/> element, draws N
// seeded random states (q within the position limits, an unlimited or
// continuous joint in [-pi, pi]; v in [-2, 2]; a in [-5, 5]; tau =
// rnea(q, v, a2) for another random a2, so ABA's accelerations are of order
// one) and times, single thread:
//
//   fk        forwardKinematics(q) + updateFramePlacements
//   jacobian  computeFrameJacobian(q, tool, LOCAL_WORLD_ALIGNED) (does its own FK)
//   rnea      rnea(q, v, a)
//   crba      crba(q)              (default convention, LOCAL; upper triangle)
//   aba       aba(q, v, tau)       (default convention, LOCAL)
//   crba_world, aba_world: the same with Convention::WORLD
//
// Each algorithm: a warm-up of about a quarter of a second, then B batches,
// each R passes over the N states (R chosen so that a batch lasts about
// --batch-ms); the figure is the median over the batches of the batch time
// divided by R * N, in nanoseconds per call, by the wall clock (the keys
// above, as `kinodyn bench` measures) and by the thread's CPU time (under
// "cpu_ns"; the two agree on an idle machine, and the CPU time is the less
// disturbed figure on a loaded one). Every result goes through a
// compiler barrier and a volatile sink, so no call can be optimised away.
//
// Then checks that aba(q, v, tau) gives back a2 (to 1e-8): a build whose
// Eigen layout differs from the wheel's would compute garbage here.
//
// Prints one JSON object on stdout (the figures, the robot's nq and nv, the
// check's largest error, the 1-minute load average at the end: timings on a
// loaded machine are slower). Exit status 0, 1 the self-check failed, 2 bad
// input.

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace
{

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using Vec = Eigen::VectorXd;

[[noreturn]] void usage_error(const std::string & msg)
{
  std::cerr << "pinocchio_bench: " << msg << "\n"
            << "usage: pinocchio_bench URDF [--name NAME] [--tool FRAME] [--lock JOINT]... "
               "[--gravity GX,GY,GZ] [--states N] [--batches B] [--batch-ms T] [--seed S]\n";
  std::exit(2);
}

// Compiler barrier: the object's memory is assumed read and written here.
template<typename T>
inline void escape(const T * p)
{
  asm volatile("" : : "g"(p) : "memory");
}

volatile double g_sink = 0.0;

struct Options
{
  std::string urdf, name, tool;
  std::vector<std::string> lock;
  bool have_gravity = false;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  int states = 256;
  int batches = 15;
  double batch_ms = 20.0;
  unsigned long long seed = 20240601ULL;
};

double parse_double(const std::string & s, const char * what)
{
  char * end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(x))
    usage_error(std::string("bad ") + what + ": " + s);
  return x;
}

Eigen::Vector3d parse_vec3(const std::string & s, char sep, const char * what)
{
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  if (sep == ' ')
  {
    while (ss >> item)
      v.push_back(parse_double(item, what));
  }
  else
  {
    while (std::getline(ss, item, sep))
      v.push_back(parse_double(item, what));
  }
  if (v.size() != 3)
    usage_error(std::string(what) + " needs 3 components: " + s);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Options parse_args(int argc, char ** argv)
{
  Options o;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc)
        usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--name")
      o.name = value();
    else if (a == "--tool")
      o.tool = value();
    else if (a == "--lock")
      o.lock.push_back(value());
    else if (a == "--gravity")
    {
      o.gravity = parse_vec3(value(), ',', "--gravity");
      o.have_gravity = true;
    }
    else if (a == "--states")
      o.states = static_cast<int>(parse_double(value(), "--states"));
    else if (a == "--batches")
      o.batches = static_cast<int>(parse_double(value(), "--batches"));
    else if (a == "--batch-ms")
      o.batch_ms = parse_double(value(), "--batch-ms");
    else if (a == "--seed")
      o.seed = static_cast<unsigned long long>(parse_double(value(), "--seed"));
    else if (a == "-h" || a == "--help")
    {
      std::cout << "usage: pinocchio_bench URDF [--name NAME] [--tool FRAME] [--lock JOINT]... "
                   "[--gravity GX,GY,GZ] [--states N] [--batches B] [--batch-ms T] [--seed S]\n";
      std::exit(0);
    }
    else if (!a.empty() && a[0] == '-')
      usage_error("unknown option " + a);
    else if (o.urdf.empty())
      o.urdf = a;
    else
      usage_error("more than one URDF: " + a);
  }
  if (o.urdf.empty())
    usage_error("no URDF given");
  if (o.states < 1 || o.batches < 1 || !(o.batch_ms > 0))
    usage_error("--states, --batches and --batch-ms must be positive");
  return o;
}

// An attribute of kinodyn's <kinodyn .../> element (which urdfdom ignores).
std::string kinodyn_attribute(const std::string & text, const std::string & attr)
{
  static const std::regex element(R"(<kinodyn\s[^>]*>)");
  std::smatch m;
  if (!std::regex_search(text, m, element))
    return "";
  const std::string el = m.str(0);
  const std::regex re("\\s" + attr + R"re(\s*=\s*"([^"]*)")re");
  std::smatch a;
  return std::regex_search(el, a, re) ? a.str(1) : "";
}

// The frame of a link (or a fixed frame) named `name`, never a joint's.
pinocchio::FrameIndex tool_frame(const Model & model, const std::string & name)
{
  const pinocchio::FrameType order[] = {
    pinocchio::BODY, pinocchio::FIXED_JOINT, pinocchio::OP_FRAME};
  for (const auto type : order)
    for (std::size_t i = 0; i < model.frames.size(); ++i)
      if (model.frames[i].name == name && model.frames[i].type == type)
        return i;
  usage_error("no link or fixed frame named " + name);
}

struct State
{
  Vec q, v, a, tau;
  Vec a2; // tau = rnea(q, v, a2): aba(q, v, tau) must give it back
};

std::vector<State> sample_states(const Model & model, Data & data, int n, unsigned long long seed)
{
  std::mt19937_64 rng(seed);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  std::vector<State> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
  {
    State s;
    s.q = Vec::Zero(model.nq);
    for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j)
    {
      const auto & jm = model.joints[j];
      if (jm.nv() != 1)
        usage_error("joint " + model.names[j] + " has nv != 1; only 1-DoF joints are supported");
      const int iq = jm.idx_q();
      if (jm.nq() == 2) // continuous revolute: (cos, sin)
      {
        const double th = uniform(-M_PI, M_PI);
        s.q[iq] = std::cos(th);
        s.q[iq + 1] = std::sin(th);
      }
      else if (jm.nq() == 1)
      {
        double lo = model.lowerPositionLimit[iq], hi = model.upperPositionLimit[iq];
        if (!std::isfinite(lo) || !std::isfinite(hi) || hi - lo > 1e6 || !(hi > lo))
          lo = -M_PI, hi = M_PI;
        s.q[iq] = uniform(lo, hi);
      }
      else
        usage_error("joint " + model.names[j] + " has nq = " + std::to_string(jm.nq()));
    }
    s.v = Vec(model.nv);
    s.a = Vec(model.nv);
    Vec & a2 = s.a2;
    a2.resize(model.nv);
    for (int i = 0; i < model.nv; ++i)
      s.v[i] = uniform(-2.0, 2.0);
    for (int i = 0; i < model.nv; ++i)
      s.a[i] = uniform(-5.0, 5.0);
    for (int i = 0; i < model.nv; ++i)
      a2[i] = uniform(-5.0, 5.0);
    s.tau = pinocchio::rnea(model, data, s.q, s.v, a2);
    out.push_back(std::move(s));
  }
  return out;
}

using Clock = std::chrono::steady_clock;

// This thread's CPU time, ns: unlike the wall clock, it does not count the
// time the thread waits for a core on a loaded machine.
double thread_cpu_ns()
{
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> x)
{
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

struct Timing
{
  double wall_ns; // median over the batches, wall clock, per call
  double cpu_ns;  // the same with the thread's CPU time
};

// Median ns per call of `call(state)` over the states; see the file's header.
template<typename F>
Timing time_ns(const std::vector<State> & states, const Options & o, F && call)
{
  auto pass = [&]() {
    for (const State & s : states)
      call(s);
  };
  // warm-up, about 0.25 s (at least one pass), which also calibrates R
  long passes = 0;
  const auto t0 = Clock::now();
  double elapsed = 0.0;
  do
  {
    pass();
    ++passes;
    elapsed = std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
  } while (elapsed < 0.25e9);
  const double ns_per_pass = elapsed / static_cast<double>(passes);
  const long reps = std::max(1L, static_cast<long>(std::ceil(o.batch_ms * 1e6 / ns_per_pass)));
  const double calls = static_cast<double>(reps) * static_cast<double>(states.size());

  std::vector<double> wall, cpu;
  for (int b = 0; b < o.batches; ++b)
  {
    const double c0 = thread_cpu_ns();
    const auto start = Clock::now();
    for (long r = 0; r < reps; ++r)
      pass();
    const double ns = std::chrono::duration<double, std::nano>(Clock::now() - start).count();
    const double c1 = thread_cpu_ns();
    wall.push_back(ns / calls);
    cpu.push_back((c1 - c0) / calls);
  }
  return {median(wall), median(cpu)};
}

std::string json_string(const std::string & s)
{
  std::string out = "\"";
  for (const char c : s)
  {
    if (c == '"' || c == '\\')
      out += '\\', out += c;
    else if (static_cast<unsigned char>(c) < 0x20)
    {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    }
    else
      out += c;
  }
  return out + "\"";
}

} // namespace

int main(int argc, char ** argv)
{
  const Options o = parse_args(argc, argv);

  std::ifstream in(o.urdf);
  if (!in)
    usage_error("cannot read " + o.urdf);
  std::stringstream text;
  text << in.rdbuf();
  const std::string urdf_text = text.str();

  Model full;
  try
  {
    pinocchio::urdf::buildModel(o.urdf, full);
  }
  catch (const std::exception & e)
  {
    usage_error(o.urdf + ": " + e.what());
  }

  Model model;
  if (o.lock.empty())
    model = full;
  else
  {
    std::vector<pinocchio::JointIndex> ids;
    for (const auto & name : o.lock)
    {
      if (!full.existJointName(name))
        usage_error("--lock " + name + ": no such joint");
      ids.push_back(full.getJointId(name));
    }
    model = pinocchio::buildReducedModel(full, ids, pinocchio::neutral(full));
  }

  if (o.have_gravity)
    model.gravity.linear(o.gravity);
  else
  {
    const std::string g = kinodyn_attribute(urdf_text, "gravity");
    if (!g.empty())
      model.gravity.linear(parse_vec3(g, ' ', "<kinodyn gravity>"));
  }

  std::string tool = o.tool.empty() ? kinodyn_attribute(urdf_text, "tool") : o.tool;
  if (tool.empty())
    usage_error("no --tool and no <kinodyn tool=...> in " + o.urdf);
  const pinocchio::FrameIndex fid = tool_frame(model, tool);

  std::string name = o.name;
  if (name.empty())
  {
    name = o.urdf.substr(o.urdf.find_last_of('/') + 1);
    const auto dot = name.rfind(".urdf");
    if (dot != std::string::npos)
      name = name.substr(0, dot);
  }

  Data data(model);
  const std::vector<State> states = sample_states(model, data, o.states, o.seed);
  pinocchio::Data::Matrix6x J = pinocchio::Data::Matrix6x::Zero(6, model.nv);

  const Timing fk = time_ns(states, o, [&](const State & s) {
    pinocchio::forwardKinematics(model, data, s.q);
    pinocchio::updateFramePlacements(model, data);
    escape(&data);
    g_sink = data.oMf[fid].translation()[0];
  });
  const Timing jac = time_ns(states, o, [&](const State & s) {
    pinocchio::computeFrameJacobian(model, data, s.q, fid, pinocchio::LOCAL_WORLD_ALIGNED, J);
    escape(J.data());
    g_sink = J(0, model.nv - 1);
  });
  const Timing rnea = time_ns(states, o, [&](const State & s) {
    const Vec & tau = pinocchio::rnea(model, data, s.q, s.v, s.a);
    escape(tau.data());
    g_sink = tau[model.nv - 1];
  });
  const Timing crba = time_ns(states, o, [&](const State & s) {
    const auto & M = pinocchio::crba(model, data, s.q);
    escape(M.data());
    g_sink = M(0, model.nv - 1);
  });
  const Timing aba = time_ns(states, o, [&](const State & s) {
    const Vec & qdd = pinocchio::aba(model, data, s.q, s.v, s.tau);
    escape(qdd.data());
    g_sink = qdd[0];
  });
  const Timing crba_world = time_ns(states, o, [&](const State & s) {
    const auto & M = pinocchio::crba(model, data, s.q, pinocchio::Convention::WORLD);
    escape(M.data());
    g_sink = M(0, model.nv - 1);
  });
  const Timing aba_world = time_ns(states, o, [&](const State & s) {
    const Vec & qdd = pinocchio::aba(model, data, s.q, s.v, s.tau, pinocchio::Convention::WORLD);
    escape(qdd.data());
    g_sink = qdd[0];
  });

  // Self-check (a build whose Eigen layout differs from the wheel's gives
  // garbage here, if it does not crash): ABA inverts RNEA, in both conventions.
  double aba_error = 0.0;
  for (const State & s : states)
  {
    aba_error = std::max(aba_error, (pinocchio::aba(model, data, s.q, s.v, s.tau) - s.a2).cwiseAbs().maxCoeff());
    aba_error = std::max(
      aba_error, (pinocchio::aba(model, data, s.q, s.v, s.tau, pinocchio::Convention::WORLD) - s.a2)
                   .cwiseAbs()
                   .maxCoeff());
  }
  if (!(aba_error <= 1e-8))
  {
    std::cerr << "pinocchio_bench: self-check failed: |aba(rnea(a)) - a| = " << aba_error << "\n";
    return 1;
  }

  std::string loadavg;
  {
    std::ifstream la("/proc/loadavg");
    std::getline(la, loadavg);
    loadavg = loadavg.substr(0, loadavg.find(' '));
  }

  const char * keys[] = {"fk", "jacobian", "rnea", "crba", "aba", "crba_world", "aba_world"};
  const Timing t[] = {fk, jac, rnea, crba, aba, crba_world, aba_world};
  std::printf(
    "{\"robot\": %s, \"pinocchio\": %s, \"urdf\": %s, \"tool\": %s, \"nq\": %d, \"nv\": %d, "
    "\"states\": %d, \"batches\": %d, \"aba_check\": %.1e, \"loadavg_1min\": %s",
    json_string(name).c_str(), json_string(PINOCCHIO_VERSION).c_str(),
    json_string(o.urdf).c_str(), json_string(tool).c_str(), model.nq, model.nv, o.states,
    o.batches, aba_error, loadavg.empty() ? "null" : loadavg.c_str());
  for (int k = 0; k < 7; ++k)
    std::printf(", \"%s\": %.2f", keys[k], t[k].wall_ns);
  std::printf(", \"cpu_ns\": {");
  for (int k = 0; k < 7; ++k)
    std::printf("%s\"%s\": %.2f", k ? ", " : "", keys[k], t[k].cpu_ns);
  std::printf("}}\n");
  return 0;
}
