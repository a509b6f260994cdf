// The field's reference, side by side: OMPL's LTLPlanner (Plaku's lead-guided planner
// over the product of an automaton and a propositional decomposition) on an auvplan
// mission projected to the plane. `auvplan bench` writes this file into its output
// directory and compiles it with `g++ -O2 ompl_peer.cpp $(pkg-config --cflags --libs
// ompl)` when libompl-dev is installed.
//
// Model: a unicycle (SE2 state; controls speed in [cruise, max] and turn rate in
// [-max, max]), propagated with Euler steps of dt. Decomposition: OMPL's
// GridDecomposition made propositional (a region holds area i when the cell overlaps
// the area's footprint), cells blocked by obstacles removed from the adjacency.
// Automata: OMPL's CoverageAutomaton (F a1 & ... & F aN) or SequenceAutomaton
// (F(a1 & F(a2 & ...)), weaker than the paper's ordered spec: other areas may be
// entered out of turn). Obstacles: spheres as discs of their full radius, boxes as
// rectangles, inflated by the clearance. Depth, seafloor and currents are not modelled.
//
// Input on stdin, one item per line:
//   bounds X0 X1 Y0 Y1 | start X Y YAW_RAD | speed MIN MAX | turn RATE | dt S
//   clearance C | grid CELLS | circle CX CY R | box X0 Y0 X1 Y1 | area X0 Y0 X1 Y1
//   spec coverage|sequence | time_limit S | seed K
// Output: one line `solved 0|1 time_s T length_m L` (wall time: decomposition, product
// graph and planning; L: the solution's length in the plane, 0 when none).

#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/control/planners/ltl/Automaton.h>
#include <ompl/control/planners/ltl/LTLPlanner.h>
#include <ompl/control/planners/ltl/LTLProblemDefinition.h>
#include <ompl/control/planners/ltl/LTLSpaceInformation.h>
#include <ompl/control/planners/ltl/ProductGraph.h>
#include <ompl/control/planners/ltl/PropositionalDecomposition.h>
#include <ompl/control/planners/ltl/World.h>
#include <ompl/control/planners/syclop/GridDecomposition.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace oc = ompl::control;

using Rect = std::array<double, 4>;

struct Mission
{
    Rect bounds{0, 1, 0, 1};
    double x = 0, y = 0, yaw = 0;
    double vmin = 1, vmax = 1, turn = 0.5, dt = 1, clearance = 0;
    int grid = 20;
    std::vector<std::array<double, 3>> circles;
    std::vector<Rect> boxes, areas;
    std::string spec = "coverage";
    double time_limit = 30;
    unsigned long seed = 1;
};

static bool freePoint(const Mission &m, double x, double y, double margin)
{
    if (x < m.bounds[0] || x > m.bounds[1] || y < m.bounds[2] || y > m.bounds[3])
        return false;
    for (const auto &c : m.circles)
        if (std::hypot(x - c[0], y - c[1]) < c[2] + margin)
            return false;
    for (const auto &b : m.boxes)
        if (x > b[0] - margin && x < b[2] + margin && y > b[1] - margin && y < b[3] + margin)
            return false;
    return true;
}

class Grid2 : public oc::GridDecomposition
{
public:
    Grid2(int len, const ob::RealVectorBounds &b) : oc::GridDecomposition(len, 2, b) {}
    void project(const ob::State *s, std::vector<double> &coord) const override
    {
        const auto *se2 = s->as<ob::SE2StateSpace::StateType>();
        coord.resize(2);
        coord[0] = se2->getX();
        coord[1] = se2->getY();
    }
    void sampleFullState(const ob::StateSamplerPtr &sampler, const std::vector<double> &coord,
                         ob::State *s) const override
    {
        sampler->sampleUniform(s);
        s->as<ob::SE2StateSpace::StateType>()->setXY(coord[0], coord[1]);
    }
};

class GridProps : public oc::PropositionalDecomposition
{
public:
    GridProps(const std::shared_ptr<Grid2> &g, const Mission &m) : oc::PropositionalDecomposition(g), m_(m)
    {
        const int n = g->getNumRegions();
        blocked_.resize(n);
        cells_.resize(n);
        const double w = (m.bounds[1] - m.bounds[0]) / m.grid, h = (m.bounds[3] - m.bounds[2]) / m.grid;
        for (int r = 0; r < n; ++r)
        {
            const int i = r % m.grid, j = r / m.grid;
            cells_[r] = {m.bounds[0] + i * w, m.bounds[2] + j * h, m.bounds[0] + (i + 1) * w,
                         m.bounds[2] + (j + 1) * h};
            blocked_[r] = !freePoint(m, 0.5 * (cells_[r][0] + cells_[r][2]), 0.5 * (cells_[r][1] + cells_[r][3]),
                                     m.clearance);
        }
    }
    oc::World worldAtRegion(int rid) override
    {
        oc::World w(m_.areas.size());
        for (unsigned i = 0; i < m_.areas.size(); ++i)
        {
            const Rect &a = m_.areas[i], &c = cells_[rid];
            w[i] = a[0] < c[2] && a[2] > c[0] && a[1] < c[3] && a[3] > c[1];
        }
        return w;
    }
    int getNumProps() const override
    {
        return m_.areas.size();
    }
    void getNeighbors(int rid, std::vector<int> &neighbors) const override
    {
        std::vector<int> all;
        decomp_->getNeighbors(rid, all);
        neighbors.clear();
        if (blocked_[rid])
            return;
        for (int q : all)
            if (!blocked_[q])
                neighbors.push_back(q);
    }

private:
    Mission m_;
    std::vector<bool> blocked_;
    std::vector<Rect> cells_;
};

int main()
{
    Mission m;
    std::string line;
    while (std::getline(std::cin, line))
    {
        std::istringstream in(line);
        std::string k;
        if (!(in >> k))
            continue;
        if (k == "bounds")
            in >> m.bounds[0] >> m.bounds[1] >> m.bounds[2] >> m.bounds[3];
        else if (k == "start")
            in >> m.x >> m.y >> m.yaw;
        else if (k == "speed")
            in >> m.vmin >> m.vmax;
        else if (k == "turn")
            in >> m.turn;
        else if (k == "dt")
            in >> m.dt;
        else if (k == "clearance")
            in >> m.clearance;
        else if (k == "grid")
            in >> m.grid;
        else if (k == "circle")
        {
            std::array<double, 3> c{};
            in >> c[0] >> c[1] >> c[2];
            m.circles.push_back(c);
        }
        else if (k == "box" || k == "area")
        {
            Rect r{};
            in >> r[0] >> r[1] >> r[2] >> r[3];
            (k == "box" ? m.boxes : m.areas).push_back(r);
        }
        else if (k == "spec")
            in >> m.spec;
        else if (k == "time_limit")
            in >> m.time_limit;
        else if (k == "seed")
            in >> m.seed;
        else
        {
            std::cerr << "ompl_peer: unknown line: " << line << "\n";
            return 2;
        }
        if (in.fail())
        {
            std::cerr << "ompl_peer: bad line: " << line << "\n";
            return 2;
        }
    }
    if (m.areas.empty() || m.grid < 1)
    {
        std::cerr << "ompl_peer: need at least one area and a grid\n";
        return 2;
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(m.seed);
    const auto t0 = std::chrono::steady_clock::now();

    auto space = std::make_shared<ob::SE2StateSpace>();
    ob::RealVectorBounds b(2);
    b.setLow(0, m.bounds[0]);
    b.setHigh(0, m.bounds[1]);
    b.setLow(1, m.bounds[2]);
    b.setHigh(1, m.bounds[3]);
    space->setBounds(b);
    auto cspace = std::make_shared<oc::RealVectorControlSpace>(space, 2);
    ob::RealVectorBounds cb(2);
    cb.setLow(0, m.vmin);
    cb.setHigh(0, m.vmax);
    cb.setLow(1, -m.turn);
    cb.setHigh(1, m.turn);
    cspace->setBounds(cb);
    auto si = std::make_shared<oc::SpaceInformation>(space, cspace);
    si->setStateValidityChecker([&m](const ob::State *s) {
        const auto *se2 = s->as<ob::SE2StateSpace::StateType>();
        return freePoint(m, se2->getX(), se2->getY(), m.clearance);
    });
    const double dt = m.dt;
    si->setStatePropagator([dt](const ob::State *start, const oc::Control *c, double duration, ob::State *out) {
        const auto *s = start->as<ob::SE2StateSpace::StateType>();
        const double *u = c->as<oc::RealVectorControlSpace::ControlType>()->values;
        double x = s->getX(), y = s->getY(), th = s->getYaw();
        for (double t = 0; t < duration - 1e-9; t += dt)
        {
            const double h = std::min(dt, duration - t);
            x += u[0] * std::cos(th) * h;
            y += u[0] * std::sin(th) * h;
            th += u[1] * h;
        }
        auto *o = out->as<ob::SE2StateSpace::StateType>();
        o->setXY(x, y);
        o->setYaw(std::remainder(th, 2.0 * M_PI));
    });
    si->setPropagationStepSize(dt);
    si->setMinMaxControlDuration(1, 20);

    auto grid = std::make_shared<Grid2>(m.grid, b);
    auto props = std::make_shared<GridProps>(grid, m);
    const unsigned np = m.areas.size();
    auto aut = m.spec == "sequence" ? oc::Automaton::SequenceAutomaton(np) : oc::Automaton::CoverageAutomaton(np);
    auto product = std::make_shared<oc::ProductGraph>(props, aut);
    auto ltlsi = std::make_shared<oc::LTLSpaceInformation>(si, product);
    auto pdef = std::make_shared<oc::LTLProblemDefinition>(ltlsi);
    ob::ScopedState<ob::SE2StateSpace> start(space);
    start->setXY(m.x, m.y);
    start->setYaw(m.yaw);
    pdef->addLowerStartState(start.get());
    oc::LTLPlanner planner(ltlsi, product);
    planner.setProblemDefinition(pdef);
    const ob::PlannerStatus st = planner.ob::Planner::solve(m.time_limit);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool solved = st == ob::PlannerStatus::EXACT_SOLUTION;
    // Path length in the plane: the lower-level path at every propagation step.
    double length_m = 0.0;
    if (solved)
    {
        if (auto lower = std::dynamic_pointer_cast<oc::PathControl>(pdef->getLowerSolutionPath()))
        {
            lower->interpolate();
            for (std::size_t i = 1; i < lower->getStateCount(); ++i)
            {
                const auto *a = lower->getState(i - 1)->as<ob::SE2StateSpace::StateType>();
                const auto *c = lower->getState(i)->as<ob::SE2StateSpace::StateType>();
                length_m += std::hypot(c->getX() - a->getX(), c->getY() - a->getY());
            }
        }
    }
    std::cout << "solved " << (solved ? 1 : 0) << " time_s " << secs << " length_m " << length_m << "\n";
    return 0;
}
