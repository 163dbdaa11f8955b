// The report: its figures' data, the page's structure (parsed by libxml2's
// XML parser: the page is polyglot HTML5, so well-formed XML), the run-file
// reader's errors, and the page in a real browser (headless Chromium).

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <libxml/parser.h>
#include <libxml/xpath.h>
#include <libxml/xpathInternals.h>
#include <png.h>

#include "app/mechanism_command.hpp"
#include "report/figures.hpp"
#include "report/mechanism_report.hpp"
#include "report/report.hpp"
#include "report/run_files.hpp"
#include "report/sweep_report.hpp"
#include "validation/output.hpp"
#include "validation/runner.hpp"
#include "validation/scenario.hpp"
#include "validation/sweep.hpp"
#include "validation/sweep_run.hpp"

namespace fivebar::report {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("fivebar-report-test-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// The first 100 ms of the paper's Fig. 3 move (L = 800): a compensator run,
/// so every figure applies, and the zoomed views too (it settles in 12 ms,
/// within a fifth of the run).
fs::path compensator_run(const std::string& name) {
  validation::Scenario s = validation::builtin_paper_fig3();
  s.t_end = 0.1;
  const fs::path dir = fresh_dir(name);
  validation::write_outputs(validation::run_scenario(s), dir, true);
  return dir;
}

const xmlChar* xml_str(const std::string& s) { return reinterpret_cast<const xmlChar*>(s.c_str()); }

/// A parsed page with XPath queries in the XHTML (h:) and SVG (s:) namespaces.
class Xml {
 public:
  explicit Xml(const std::string& text) {
    doc_ = xmlReadMemory(text.data(), static_cast<int>(text.size()), "report.html", nullptr, XML_PARSE_NONET);
    if (!doc_) return;
    ctx_ = xmlXPathNewContext(doc_);
    xmlXPathRegisterNs(ctx_, xml_str("h"), xml_str("http://www.w3.org/1999/xhtml"));
    xmlXPathRegisterNs(ctx_, xml_str("s"), xml_str("http://www.w3.org/2000/svg"));
  }
  ~Xml() {
    if (ctx_) xmlXPathFreeContext(ctx_);
    if (doc_) xmlFreeDoc(doc_);
  }
  Xml(const Xml&) = delete;
  Xml& operator=(const Xml&) = delete;
  bool ok() const { return doc_ != nullptr; }

  int count(const std::string& xpath) const {
    xmlXPathObjectPtr r = xmlXPathEvalExpression(xml_str(xpath), ctx_);
    const int n = r && r->nodesetval ? r->nodesetval->nodeNr : -1;
    xmlXPathFreeObject(r);
    return n;
  }
  std::string text(const std::string& xpath) const {
    xmlXPathObjectPtr r = xmlXPathEvalExpression(xml_str("string(" + xpath + ")"), ctx_);
    std::string s = r && r->stringval ? reinterpret_cast<const char*>(r->stringval) : "";
    xmlXPathFreeObject(r);
    return s;
  }

 private:
  xmlDocPtr doc_ = nullptr;
  xmlXPathContextPtr ctx_ = nullptr;
};

TEST(ReportPage, IsWellFormedAndHoldsTheVerdictTheTablesAndEveryFigure) {
  const fs::path dir = compensator_run("complete");
  const fs::path page = write_report(dir);
  const Xml xml(slurp(page));
  ASSERT_TRUE(xml.ok()) << page << " is not well-formed XML";

  EXPECT_THAT(xml.text("//h:header[@id='verdict']/h:h1"), HasSubstr("PASS: paper-fig3"));
  EXPECT_EQ(xml.count("//h:p[@id='figures-notice']"), 0) << xml.text("//h:p[@id='figures-notice']");
  // two plant columns and a threshold column, one row per metric
  EXPECT_GE(xml.count("//h:table[@id='metric-table']/h:tr"), 15);
  EXPECT_EQ(xml.count("//h:table[@id='solver-table']/h:tr"), 3);
  // the scenario table names the DAE's Newton coefficient in force (ggl at
  // rtol 1e-8: the rule's 0.02, docs/dae.md)
  EXPECT_THAT(xml.text("//h:section[@id='scenario']"), HasSubstr("ggl, rtol 1e-08, atol 1e-10, Newton coefficient 0.02"));

  const std::vector<FigureSpec> specs = figure_specs(read_run(dir));
  std::vector<std::string> ids;
  for (const FigureSpec& f : specs) ids.push_back(f.id);
  EXPECT_THAT(ids, ::testing::ElementsAre("angles", "angles-start", "tracking", "disagreement", "drift", "torques",
                                          "torques-start", "observer", "observer-start", "energy"));
  for (const std::string& id : ids) {
    EXPECT_EQ(xml.count("//h:figure[@id='fig-" + id + "']/s:svg"), 1) << id;
    // gnuplot drew a curve for each series: one path per legend entry at least
    EXPECT_GE(xml.count("//h:figure[@id='fig-" + id + "']/s:svg//s:path"), 4) << id;
  }
  // ids stay unique across the inlined SVGs
  EXPECT_EQ(xml.count("//*[@id='gpPt0']"), 0);
  EXPECT_EQ(xml.count("//*[@id='angles-gpPt0']"), 1);
  EXPECT_EQ(xml.count("//h:figure[@id='fig-linkage']/s:svg//s:line[@id='link3']"), 1);
  EXPECT_EQ(xml.count("//h:input[@id='linkage-slider']"), 1);
  EXPECT_EQ(xml.count("//h:button[@id='linkage-play']"), 1);
  // the data files, linked relative to the page
  for (const char* file : {"summary.json", "dae.csv", "ode.csv"}) {
    EXPECT_EQ(xml.count(std::string("//h:footer//h:a[@href='") + file + "']"), 1) << file;
  }
}

TEST(ReportPage, AnimationFramesAreClosedLinkagesOfTheRealLinkLengths) {
  // An independent check of the drawing: every frame's end effector reached
  // along arm A and along arm B must coincide (the DAE keeps |phi| near
  // 1e-10 m at rtol 1e-8), and |A1 - O1| must be a1. The frames are written
  // with 6 significant digits of coordinates below 1 m: each is rounded by
  // at most 5e-7 m, a difference or a length by at most 2e-6 m.
  const fs::path dir = compensator_run("frames");
  const Xml xml(slurp(write_report(dir)));
  ASSERT_TRUE(xml.ok());
  const nlohmann::json data = nlohmann::json::parse(xml.text("//h:script[@id='linkage-data']"));
  const model::Parameters p;
  ASSERT_GE(data["frames"].size(), 50U);
  EXPECT_NEAR(data["c"].get<double>(), p.base_distance, 1e-9);
  for (const nlohmann::json& f : data["frames"]) {
    EXPECT_NEAR(f[5].get<double>(), f[7].get<double>(), 2e-6);
    EXPECT_NEAR(f[6].get<double>(), f[8].get<double>(), 2e-6);
    EXPECT_NEAR(std::hypot(f[1].get<double>(), f[2].get<double>()), p.links[0].length, 2e-6);
    EXPECT_NEAR(std::hypot(f[3].get<double>() - p.base_distance, f[4].get<double>()), p.links[1].length, 2e-6);
  }
}

// --- a mechanism run's page ---------------------------------------------------

/// `fivebar mechanism` on a shipped linkage for t_end seconds into a fresh directory.
fs::path mechanism_run(const std::string& name, const std::string& robot, double t_end, bool pd = false) {
  app::MechanismArgs a;
  a.file = std::string(FIVEBAR_SCENARIO_DIR) + "/robots/" + robot;
  a.t_end = t_end;
  a.out = fresh_dir(name).string();
  a.force = true;
  if (pd) a.kp = {30, 30}, a.kd = {3, 3}, a.target_deg = {100, 110};
  EXPECT_EQ(app::run_mechanism_command(a), 0);
  return a.out;
}

TEST(MechanismPage, IsWellFormedAndHoldsTheChecksTheCoordinatesAndTheFigures) {
  const fs::path dir = mechanism_run("mechanism-page", "four-bar.yaml", 0.2);
  ASSERT_TRUE(fs::exists(dir / "report.html"));
  EXPECT_TRUE(is_mechanism_run(dir));
  EXPECT_FALSE(is_mechanism_run(compensator_run("not-a-mechanism")));
  const MechanismRunFiles run = read_mechanism_run(dir);
  const Xml xml(slurp(dir / "report.html"));
  ASSERT_TRUE(xml.ok()) << "report.html is not well-formed XML";
  EXPECT_THAT(xml.text("//h:header[@id='verdict']/h:h1"), HasSubstr("PASS: four-bar"));
  EXPECT_EQ(xml.count("//h:p[@id='figures-notice']"), 0) << xml.text("//h:p[@id='figures-notice']");
  // a row per check under the header row, a row per coordinate, a row per plant
  EXPECT_EQ(xml.count("//h:table[@id='checks-table']/h:tr"), static_cast<int>(run.summary["checks"].size()) + 1);
  EXPECT_EQ(xml.count("//h:table[@id='coordinates-table']/h:tr"), 4);
  EXPECT_EQ(xml.count("//h:table[@id='plants-table']/h:tr"), 3);
  const std::vector<FigureSpec> specs = mechanism_figure_specs(run);
  std::vector<std::string> ids;
  for (const FigureSpec& f : specs) ids.push_back(f.id);
  // revolute coordinates only, and no inputs on a passive run
  EXPECT_THAT(ids, ::testing::ElementsAre("angles", "difference", "closure", "multipliers", "energy"));
  EXPECT_EQ(specs[0].series.size(), 6U);  // three coordinates, two plants
  EXPECT_EQ(specs[3].series.size(), 2U);  // the four-bar's two closure rows, the DAE's alone
  for (const std::string& id : ids) EXPECT_EQ(xml.count("//h:figure[@id='fig-" + id + "']/s:svg"), 1) << id;
  EXPECT_EQ(xml.count("//h:figure[@id='fig-linkage']/s:svg//s:polygon[@id='body-2']"), 1);
  for (const char* file : {"summary.json", "dae.csv", "ode.csv", "linkage.json"}) {
    EXPECT_EQ(xml.count(std::string("//h:footer//h:a[@href='") + file + "']"), 1) << file;
  }
  // `fivebar report DIR` makes the same page again from the files
  const std::string first = slurp(dir / "report.html");
  write_mechanism_report(dir);
  EXPECT_EQ(slurp(dir / "report.html"), first);
}

TEST(MechanismPage, AnimationFramesAreTheFourBarOfTheFileClosed) {
  // An independent check of the drawing against the file's geometry: the
  // crank, the coupler and the rocker keep their lengths (0.1, 0.35, 0.25
  // m), the crank and the rocker turn about the ground pivots (0, 0) and
  // (0.3, 0), the coupler's end meets the rocker's (the closure pin B;
  // the DAE keeps |phi| near 1e-10 m), and each frame's crank angle is the
  // one dae.csv holds at its time. Coordinates below 1 m are written with 6
  // significant digits: a length or a distance is off by at most 2e-6 m.
  const fs::path dir = mechanism_run("mechanism-frames", "four-bar.yaml", 0.5);
  const MechanismRunFiles run = read_mechanism_run(dir);
  const nlohmann::json data = nlohmann::json::parse(Xml(slurp(dir / "report.html")).text("//h:script[@id='linkage-data']"));
  EXPECT_EQ(data["sizes"], nlohmann::json::parse("[2,2,2]"));
  ASSERT_GE(data["frames"].size(), 100U);
  const Table full = parse_csv(slurp(dir / "dae.csv"), "dae.csv");
  for (const nlohmann::json& f : data["frames"]) {
    auto x = [&](int k) { return f[static_cast<std::size_t>(1 + 2 * k)].get<double>(); };
    auto y = [&](int k) { return f[static_cast<std::size_t>(2 + 2 * k)].get<double>(); };
    EXPECT_NEAR(std::hypot(x(0), y(0)), 0.0, 2e-6);                   // the crank's pivot
    EXPECT_NEAR(std::hypot(x(1) - x(0), y(1) - y(0)), 0.1, 2e-6);     // crank
    EXPECT_NEAR(std::hypot(x(2) - x(1), y(2) - y(1)), 0.0, 2e-6);     // the crank pin
    EXPECT_NEAR(std::hypot(x(3) - x(2), y(3) - y(2)), 0.35, 2e-6);    // coupler
    EXPECT_NEAR(std::hypot(x(4) - 0.3, y(4)), 0.0, 2e-6);             // the rocker's pivot
    EXPECT_NEAR(std::hypot(x(5) - x(4), y(5) - y(4)), 0.25, 2e-6);    // rocker
    EXPECT_NEAR(std::hypot(x(5) - x(3), y(5) - y(3)), 0.0, 2e-6);     // pin B closed
    const auto row = static_cast<std::size_t>(std::lround(f[0].get<double>() / 1e-3));
    ASSERT_LT(row, full.rows());
    const double theta2 = full["q_theta2"][row];
    EXPECT_NEAR(x(1), 0.1 * std::cos(theta2), 2e-6);
    EXPECT_NEAR(y(1), 0.1 * std::sin(theta2), 2e-6);
  }
  EXPECT_NEAR(data["frames"].back()[0].get<double>(), 0.5, 1e-12);  // the last row is always drawn
}

TEST(MechanismPage, APdRunShowsTheInputsAndAMissingFileIsNamed) {
  const fs::path dir = mechanism_run("mechanism-pd", "five-bar.yaml", 0.2, true);
  const MechanismRunFiles run = read_mechanism_run(dir);
  std::vector<std::string> ids;
  for (const FigureSpec& f : mechanism_figure_specs(run)) ids.push_back(f.id);
  EXPECT_THAT(ids, ::testing::Contains("inputs"));
  // the PD law named with its gains, and how each plant served it
  const Xml xml(slurp(dir / "report.html"));
  EXPECT_THAT(xml.text("//h:section[@id='mechanism']/h:p"), HasSubstr("kp = (30, 30)"));
  EXPECT_EQ(xml.count("//h:table[@id='performance-table']/h:tr"), 3);
  EXPECT_TRUE(run.summary["metrics"]["dae"]["final_error"].is_number());
  fs::remove(dir / "linkage.json");
  EXPECT_THAT([&] { read_mechanism_run(dir); }, ::testing::ThrowsMessage<RunFilesError>(HasSubstr("linkage.json: cannot be read")));
}

TEST(MechanismPage, WithoutGnuplotEveryFigureSaysWhyAndTheRestIsThere) {
  const fs::path dir = mechanism_run("mechanism-no-gnuplot", "four-bar.yaml", 0.1);
  const MechanismRunFiles run = read_mechanism_run(dir);
  const Xml xml(slurp(write_mechanism_report(dir, "/nonexistent/gnuplot")));
  ASSERT_TRUE(xml.ok());
  EXPECT_THAT(xml.text("//h:p[@id='figures-notice']"), HasSubstr("gnuplot was not found"));
  for (const FigureSpec& f : mechanism_figure_specs(run)) {
    EXPECT_EQ(xml.count("//h:figure[@id='fig-" + f.id + "']/s:svg"), 0) << f.id;
    EXPECT_THAT(xml.text("//h:figure[@id='fig-" + f.id + "']/h:p"), HasSubstr("Figure missing")) << f.id;
  }
  // the verdict, the tables and the drawing need no gnuplot
  EXPECT_THAT(xml.text("//h:header[@id='verdict']/h:h1"), HasSubstr("PASS: four-bar"));
  EXPECT_EQ(xml.count("//h:table[@id='checks-table']/h:tr"), static_cast<int>(run.summary["checks"].size()) + 1);
  EXPECT_EQ(xml.count("//h:figure[@id='fig-linkage']/s:svg//s:polygon[@id='body-2']"), 1);
}

TEST(MechanismPage, AFileOfAnotherRunIsRefusedByItsRecordedDigest) {
  // Two runs of the same mechanism to different ends: their CSVs share the
  // header and the first rows, so only the record tells them apart.
  const fs::path a = mechanism_run("mechanism-mixed-a", "four-bar.yaml", 0.1);
  const fs::path b = mechanism_run("mechanism-mixed-b", "four-bar.yaml", 0.12);
  const nlohmann::json files = nlohmann::json::parse(slurp(a / "summary.json"))["run"]["files"];
  for (const char* name : {"dae.csv", "ode.csv", "linkage.json"}) {
    EXPECT_EQ(files[name]["bytes"].get<std::uintmax_t>(), fs::file_size(a / name)) << name;
  }
  EXPECT_EQ(files["dae.csv"]["rows"].get<long>(), 101);
  for (const char* name : {"ode.csv", "linkage.json"}) {
    const fs::path mixed = fresh_dir(std::string("mechanism-mixed-") + name);
    fs::copy(a, mixed, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    fs::copy_file(b / name, mixed / name, fs::copy_options::overwrite_existing);
    EXPECT_THAT([&] { write_mechanism_report(mixed); },
                ::testing::ThrowsMessage<RunFilesError>(::testing::AllOf(HasSubstr(name), HasSubstr("mixes files of different runs"),
                                                                        HasSubstr("fivebar mechanism"))))
        << name;
  }
}

TEST(MechanismPage, RunsInABrowserWithoutErrors) {
  const fs::path dir = mechanism_run("mechanism-browser", "slider-crank.yaml", 0.2);
  const fs::path work = fresh_dir("chromium-mechanism");
  const std::string chromium = std::string(FIVEBAR_CHROMIUM) +
                               " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
                               " --disable-component-update --disable-sync --disable-extensions --enable-logging=stderr --v=0"
                               " --user-data-dir=" + (work / "profile").string() + " ";
  const std::string url = "file://" + fs::absolute(dir / "report.html").string();
  ASSERT_EQ(std::system(("timeout 120 " + chromium + "--dump-dom " + url + " > " + (work / "dom.html").string() + " 2> " +
                         (work / "dom.log").string()).c_str()), 0)
      << slurp(work / "dom.log");
  const std::string dom = slurp(work / "dom.html");
  EXPECT_THAT(dom, HasSubstr("data-animation=\"ready\""));
  EXPECT_THAT(dom, ::testing::Not(HasSubstr("data-js-error=")));
  EXPECT_THAT(slurp(work / "dom.log"), ::testing::Not(HasSubstr(":CONSOLE")));
}

TEST(ReportPage, WithoutGnuplotSaysSoAndStillShowsTheTables) {
  const fs::path dir = compensator_run("no-gnuplot");
  const Xml xml(slurp(write_report(dir, "/nonexistent/gnuplot")));
  ASSERT_TRUE(xml.ok());
  EXPECT_THAT(xml.text("//h:p[@id='figures-notice']"), HasSubstr("gnuplot was not found"));
  EXPECT_EQ(xml.count("//h:section[@id='figures']//s:svg"), 0);
  EXPECT_GE(xml.count("//h:table[@id='metric-table']/h:tr"), 15);
  EXPECT_EQ(xml.count("//h:figure[@id='fig-linkage']/s:svg"), 1);
}

TEST(ReportPage, NamesFailedChecksInWords) {
  const fs::path dir = compensator_run("failed");
  nlohmann::json summary = nlohmann::json::parse(slurp(dir / "summary.json"));
  summary["verdict"] = "fail";
  summary["failed_checks"] = nlohmann::json::array(
      {{{"name", "max_constraint_drift_position"}, {"value", 3e-7}, {"limit", 1e-7}, {"unit", "m"}, {"plant", "dae"}}});
  validation::write_file_atomically(dir / "summary.json", summary.dump());
  const Xml xml(slurp(write_report(dir)));
  ASSERT_TRUE(xml.ok());
  EXPECT_THAT(xml.text("//h:header[@id='verdict']/h:h1"), HasSubstr("FAIL"));
  EXPECT_THAT(xml.text("//h:ul[@id='failed-checks']/h:li"), HasSubstr("position closure |phi| drifted to 3e-07 m; the check allows 1e-07"));
  EXPECT_EQ(xml.text("//h:table[@id='metric-table']/h:tr[h:th[starts-with(., 'position drift')]]/h:td[4]"), "fail");
}

TEST(ReportPage, ASummaryMissingAnEntryIsRefusedByName) {
  const fs::path dir = compensator_run("bad-summary");
  const std::string good = slurp(dir / "summary.json");
  nlohmann::json summary = nlohmann::json::parse(good);
  summary["scenario"].erase("checks");
  validation::write_file_atomically(dir / "summary.json", summary.dump());
  try {
    write_report(dir);
    FAIL() << "a summary without scenario.checks was accepted";
  } catch (const RunFilesError& e) {
    EXPECT_THAT(e.what(), HasSubstr("summary.json"));
    EXPECT_THAT(e.what(), HasSubstr("checks"));
  }
  // a CSV without a column the page needs: first refused as not the run's
  // file (its digest changed), then, with the record made to match, by name
  std::string csv = slurp(dir / "ode.csv");
  csv.replace(csv.find("energy"), 6, "energi");
  validation::write_file_atomically(dir / "ode.csv", csv);
  validation::write_file_atomically(dir / "summary.json", good);
  EXPECT_THAT([&] { write_report(dir); }, ::testing::ThrowsMessage<RunFilesError>(HasSubstr("mixes files of different runs")));
  summary = nlohmann::json::parse(good);
  summary["run"]["files"]["ode.csv"]["bytes"] = csv.size();
  summary["run"]["files"]["ode.csv"]["fnv1a64"] = validation::fnv1a64(csv);
  validation::write_file_atomically(dir / "summary.json", summary.dump());
  try {
    write_report(dir);
    FAIL() << "an ode.csv without its energy column was accepted";
  } catch (const RunFilesError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no column 'energy'"));
  }
}

TEST(ReportPage, ReportOfTheSameFilesIsTheSamePage) {
  const fs::path dir = compensator_run("same");
  const std::string first = slurp(write_report(dir));
  EXPECT_EQ(slurp(write_report(dir)), first);
}

// --- figure data, on hand-made tables -----------------------------------

RunFiles synthetic_run(std::size_t rows) {
  RunFiles r;
  r.summary = {{"scenario",
                {{"checks", {{"max_model_disagreement", 1e-5}, {"max_constraint_drift", 1e-7}, {"max_velocity_drift", 1e-5},
                             {"max_energy_balance_dae", 1e-4}, {"max_energy_balance_ode", 1e-6}, {"settle_tolerance", 1e-3}}},
                 {"target", {{"q_deg", {90.0, 100.0}}}},
                 {"simulation", {{"t_end", 1.0}, {"output_dt", 1e-3}}},
                 {"controller", {{"type", "pd_gravity"}, {"torque_limit", {3.0, 4.0}}}}}},
               {"metrics", {{"energy_reference", 4.0}, {"settling_time_dae", nullptr}}}};
  for (Table* t : {&r.dae, &r.ode}) {
    t->names = {"t", "q1", "q2", "q3", "q4", "u1", "u2", "energy", "work", kEnergyIntervalColumn};
    if (t == &r.dae) t->names.insert(t->names.end(), {"phi1", "phi2", "dphi1", "dphi2"});
    t->columns.assign(t->names.size(), std::vector<double>(rows, 0.0));
    for (std::size_t k = 0; k < rows; ++k) t->columns[0][k] = static_cast<double>(k) / static_cast<double>(rows - 1);
  }
  return r;
}

const FigureSpec& spec(const std::vector<FigureSpec>& specs, const std::string& id) {
  for (const FigureSpec& f : specs) {
    if (f.id == id) return f;
  }
  throw std::runtime_error("no figure " + id);
}

TEST(FigureSpecs, DifferenceWrapsAnglesAcrossPi) {
  RunFiles r = synthetic_run(3);
  r.dae.columns[1] = {0.0, std::numbers::pi - 1e-3, 1.0};
  r.ode.columns[1] = {0.0, -std::numbers::pi + 1e-3, 1.0 + 2 * std::numbers::pi};
  const std::vector<FigureSpec> specs = figure_specs(r);
  const FigureSpec& d = spec(specs, "disagreement");
  EXPECT_TRUE(d.log_y);
  EXPECT_NEAR(d.series[0].y[1], 2e-3, 1e-12);
  EXPECT_NEAR(d.series[0].y[2], 0.0, 1e-12);
}

TEST(RunFiles, TheEnergyIntervalColumnKeepsTheLargestIntervalSinceTheKeptRowBefore) {
  // E = 5, 6, 8, 8, 8 J and W = 0, 1, 2, 2, 2 J: only interval 2 is off
  // balance (dE = 2 J, dW = 1 J), by 1 J against E_ref + |E - E0| + |dE| + |dW|
  // = 4 + 3 + 2 + 1 J. Every second row kept: rows 0, 2, 4.
  const std::string csv = "t,energy,work\n0,5,0\n1,6,1\n2,8,2\n3,8,2\n4,8,2\n";
  RowPlan plan;
  plan.stride = 2;
  plan.energy_reference = 4.0;
  const Table t = parse_csv(csv, "e.csv", plan);
  EXPECT_THAT(t["t"], ::testing::ElementsAre(0.0, 2.0, 4.0));
  EXPECT_THAT(t[kEnergyIntervalColumn], ::testing::ElementsAre(0.0, 1.0 / 10.0, 0.0));
  // without E_ref (no plan for it), no column
  EXPECT_FALSE(parse_csv(csv, "e.csv").has(kEnergyIntervalColumn));
}

TEST(FigureSpecs, EnergyFigureDrawsTheCheckedQuantityWithEachPlantsLimit) {
  RunFiles r = synthetic_run(5);
  r.dae.columns[9] = {0.0, 0.0, 3e-5, 0.0, 1e-6};
  const std::vector<FigureSpec> specs = figure_specs(r, 2);  // 2 points a series: the envelope keeps the peak
  const FigureSpec& e = spec(specs, "energy");
  EXPECT_TRUE(e.log_y);
  EXPECT_THAT(e.series[0].y, ::testing::ElementsAre(0.0, 3e-5, 1e-6));
  ASSERT_EQ(e.levels.size(), 2U);
  EXPECT_DOUBLE_EQ(e.levels[0].y, 1e-4);
  EXPECT_DOUBLE_EQ(e.levels[1].y, 1e-6);
}

TEST(FigureSpecs, TrackingErrorIsTheWrappedDistanceToTheTargetWithTheSettleBand) {
  RunFiles r = synthetic_run(3);
  const double deg = M_PI / 180.0;
  r.dae.columns[1] = {0.0, 90.0 * deg + 2e-3, 90.0 * deg - 2.0 * M_PI};  // q1: off, 2e-3 off, on target a turn away
  const std::vector<FigureSpec> specs = figure_specs(r);
  const FigureSpec& e = spec(specs, "tracking");
  EXPECT_TRUE(e.log_y);
  ASSERT_EQ(e.series.size(), 4U);  // q1, q2 of DAE and ODE
  EXPECT_NEAR(e.series[0].y[0], 90.0 * deg, 1e-12);
  EXPECT_NEAR(e.series[0].y[1], 2e-3, 1e-12);
  EXPECT_NEAR(e.series[0].y[2], 0.0, 1e-12);
  ASSERT_EQ(e.levels.size(), 1U);
  EXPECT_DOUBLE_EQ(e.levels[0].y, 1e-3);
  // the angles figure carries the targets, in degrees like its curves
  const FigureSpec& a = spec(specs, "angles");
  ASSERT_EQ(a.levels.size(), 2U);
  EXPECT_DOUBLE_EQ(a.levels[0].y, 90.0);
  EXPECT_DOUBLE_EQ(a.levels[1].y, 100.0);
}

TEST(FigureSpecs, EveryLimitLiesInsideTheDrawnRange) {
  // a limit above the data (linear) and below it (log): both inside, off the frame
  FigureSpec lin{"l", "", "", "", false, {{"s", {0.0, 1.0}, {0.0, 1.0}, 0, false}}, {{"limit", 1.0}, {"low", -0.5}}};
  const auto [lo, hi] = *y_extent(lin);
  EXPECT_LT(hi, INFINITY);
  EXPECT_GT(hi, 1.0 + 0.05 * 1.5);
  EXPECT_LT(lo, -0.5 - 0.05 * 1.5);
  FigureSpec log{"g", "", "", "", true, {{"s", {0.0, 1.0}, {1e-9, 1e-8}, 0, false}}, {{"limit", 1e-5}}};
  const auto [llo, lhi] = *y_extent(log);
  EXPECT_DOUBLE_EQ(lhi, 1e-4);
  EXPECT_DOUBLE_EQ(llo, 1e-10);
  // nothing positive on a log axis: no range
  FigureSpec none{"n", "", "", "", true, {{"s", {0.0}, {0.0}, 0, false}}, {}};
  EXPECT_FALSE(y_extent(none).has_value());
}

TEST(FigureSpecs, ThinsLongSeriesButKeepsTheLastRow) {
  const RunFiles r = synthetic_run(10001);
  const std::vector<FigureSpec> specs = figure_specs(r, 1500);
  const FigureSpec& a = spec(specs, "angles");
  EXPECT_LE(a.series[0].x.size(), 1501U);
  EXPECT_GE(a.series[0].x.size(), 1000U);
  EXPECT_DOUBLE_EQ(a.series[0].x.back(), 1.0);
}

TEST(FigureSpecs, AStartTransientIsLeftToTheStartFigureAndTheRestOfTheRunIsReadable) {
  // 1e8 N m in the first row, 1 N m after; settled at 0.01 s: a 40 ms start figure
  RunFiles r = synthetic_run(101);
  r.summary["metrics"]["settling_time_dae"] = 0.01;
  for (Table* t : {&r.dae, &r.ode}) {
    t->columns[5].assign(101, 1.0);
    t->columns[5][0] = 1e8;
  }
  const std::vector<FigureSpec> specs = figure_specs(r);
  const FigureSpec& whole = spec(specs, "torques");
  EXPECT_DOUBLE_EQ(whole.y_range_from_t, 0.04);
  EXPECT_THAT(whole.caption, HasSubstr("the start reaches 1e+08 N m"));
  const auto [lo, hi] = *y_extent(whole);
  // the rest of the run (1 N m) and the saturation limits (3, 4 N m) fill the range, not 1e8
  EXPECT_GT(hi, 4.0);
  EXPECT_LT(hi, 5.0);
  EXPECT_LT(lo, -4.0);
  EXPECT_EQ(spec(specs, "torques-start").y_range_from_t, -INFINITY);  // the start figure shows it all
  EXPECT_GT(y_extent(spec(specs, "torques-start"))->second, 1e8);
}

TEST(FigureSpecs, TorqueLimitsBecomeLevelsAndObserverNeedsItsColumns) {
  const std::vector<FigureSpec> specs = figure_specs(synthetic_run(5));
  const FigureSpec& u = spec(specs, "torques");
  ASSERT_EQ(u.levels.size(), 4U);
  EXPECT_DOUBLE_EQ(u.levels[0].y, 3.0);
  EXPECT_DOUBLE_EQ(u.levels[3].y, -4.0);
  EXPECT_THROW(spec(specs, "observer"), std::runtime_error);     // no z2hat columns
  EXPECT_THROW(spec(specs, "angles-start"), std::runtime_error);  // never settles: no zoom
}

// --- the run files --------------------------------------------------------

TEST(RunFiles, CsvErrorsNameTheLineAndTheColumn) {
  try {
    parse_csv("t,q1\n0,1\n0.1\n", "x.csv");
    FAIL();
  } catch (const RunFilesError& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.csv:3: 1 cells, the header has 2"));
  }
  try {
    parse_csv("t,q1\n0,abc\n", "x.csv");
    FAIL();
  } catch (const RunFilesError& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.csv:2: column q1: 'abc' is not a finite number"));
  }
  EXPECT_THROW(parse_csv("t,q1\n0,nan\n", "x.csv"), RunFilesError);
  EXPECT_EQ(parse_csv("t,q1\n0,1.5\n1,-2e-3\n", "x.csv")["q1"][1], -2e-3);
}

TEST(RunFiles, AThinnedReadKeepsStrideRowsTheZoomAndTheLastAndFoldsEveryRow) {
  // 11 rows; u1 peaks on row 4 and the margin dips on row 7, both dropped
  // by a stride of 3 beyond t = 0.15: the folds must still see them
  std::string csv = "t,q1,q2,q3,q4,dq1,dq2,u1,u2\n";
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.1 * k;
    const double u1 = k == 4 ? 9.0 : 1.0;
    const double q3 = k == 7 ? 0.001 : 0.5;  // q1 + q3 - q2 - q4 = q3 here
    csv += std::to_string(t) + ",0,0," + std::to_string(q3) + ",0,0.3,0.4," + std::to_string(u1) + ",-2\n";
  }
  RowPlan plan;
  plan.stride = 3;
  plan.dense_until = 0.15;  // rows 0 and 1
  const Table t = parse_csv(csv, "thin.csv", plan);
  const std::vector<double> kept{0.0, 0.1, 0.3, 0.6, 0.9, 1.0};
  ASSERT_EQ(t["t"].size(), kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) EXPECT_NEAR(t["t"][i], kept[i], 1e-12);
  EXPECT_EQ(t.folds.rows, 11);
  EXPECT_DOUBLE_EQ(t.folds.peak_torque, 9.0);
  EXPECT_NEAR(t.folds.min_margin, std::sin(0.001), 1e-15);
  EXPECT_DOUBLE_EQ(t.folds.peak_velocity, 0.5);  // hypot(0.3, 0.4)
  // stride 1 keeps every row
  EXPECT_EQ(parse_csv(csv, "all.csv")["t"].size(), 11u);
}

TEST(RunFiles, ADirectoryWithoutARunIsRefusedByName) {
  EXPECT_THROW(
      {
        try {
          read_run("/nonexistent/run");
        } catch (const RunFilesError& e) {
          EXPECT_THAT(e.what(), HasSubstr("/nonexistent/run: no such directory"));
          throw;
        }
      },
      RunFilesError);
  const fs::path empty = fresh_dir("empty");
  EXPECT_THROW(
      {
        try {
          read_run(empty);
        } catch (const RunFilesError& e) {
          EXPECT_THAT(e.what(), HasSubstr("holds no run (no summary.json)"));
          throw;
        }
      },
      RunFilesError);
  std::ofstream(empty / "summary.json") << "{ not json";
  EXPECT_THROW(read_run(empty), RunFilesError);
}

// --- the page in a browser --------------------------------------------------

/// Decodes a PNG to 8-bit RGBA rows.
struct Image {
  png_uint_32 width = 0, height = 0;
  std::vector<unsigned char> rgba;
};

Image read_png(const fs::path& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  Image out;
  if (!png_image_begin_read_from_file(&img, path.c_str())) return out;
  img.format = PNG_FORMAT_RGBA;
  out.rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr)) return {};
  out.width = img.width, out.height = img.height;
  return out;
}

TEST(ReportInBrowser, PlayAdvancesTheLinkageFrames) {
  // A copy of the page that clicks Play once loaded; Chromium's virtual
  // clock runs the animation frames. The clock label and the drawing must
  // move; a copy that never clicks stays at the first frame.
  const fs::path dir = compensator_run("browser-play");
  const std::string page = slurp(write_report(dir));
  const fs::path work = fresh_dir("chromium-play");
  const std::string click =
      "<script>window.addEventListener('load', function () { document.getElementById('linkage-play').click(); });</script></body>";
  // both copies show the linkage section alone, so the screenshots frame it
  const std::string only_linkage = "<style>body > :not(#linkage):not(script){display:none}</style></head>";
  std::string still = page;
  still.replace(still.find("</head>"), 7, only_linkage);
  std::string played = still;
  played.replace(played.rfind("</body>"), 7, click);
  validation::write_file_atomically(work / "still.html", still);
  validation::write_file_atomically(work / "played.html", played);
  const std::string chromium = std::string(FIVEBAR_CHROMIUM) +
                               " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
                               " --disable-component-update --disable-sync --disable-extensions --virtual-time-budget=3000"
                               " --user-data-dir=" + (work / "profile").string() + " --window-size=1100,1400 ";
  for (const char* name : {"still", "played"}) {
    const std::string url = "file://" + fs::absolute(work / (std::string(name) + ".html")).string();
    const std::string base = (work / name).string();
    ASSERT_EQ(std::system(("timeout 120 " + chromium + "--dump-dom " + url + " > " + base + ".dom 2> " + base + ".log").c_str()), 0)
        << slurp(base + ".log");
    ASSERT_EQ(std::system(("timeout 120 " + chromium + "--screenshot=" + base + ".png " + url + " > /dev/null 2>> " + base + ".log").c_str()), 0)
        << slurp(base + ".log");
  }
  auto clock = [&](const char* name) {
    const std::string dom = slurp(work / (std::string(name) + ".dom"));
    EXPECT_THAT(dom, ::testing::Not(HasSubstr("data-js-error="))) << name;
    const std::size_t at = dom.find("id=\"linkage-time\">t = ");
    return at == std::string::npos ? -1.0 : std::atof(dom.c_str() + at + std::strlen("id=\"linkage-time\">t = "));
  };
  EXPECT_EQ(clock("still"), 0.0);
  const double t = clock("played");
  std::printf("after Play and 3 s of virtual time the linkage shows t = %.3f s\n", t);
  EXPECT_GT(t, 0.0);
  EXPECT_THAT(slurp(work / "played.dom"), HasSubstr("id=\"linkage-play\">Pause"));
  // the two screenshots differ (the moving links), and only in a small part of the page
  const Image a = read_png(work / "still.png"), b = read_png(work / "played.png");
  ASSERT_EQ(a.rgba.size(), b.rgba.size());
  std::size_t changed = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4) changed += a.rgba[i] != b.rgba[i] || a.rgba[i + 1] != b.rgba[i + 1] || a.rgba[i + 2] != b.rgba[i + 2] ? 1U : 0U;
  EXPECT_GT(changed, 50U);
  EXPECT_LT(static_cast<double>(changed) / static_cast<double>(a.width * a.height), 0.05);
}

TEST(ReportInBrowser, LoadsFromDiskWithoutConsoleMessagesAndRendersAPage) {
  const fs::path dir = compensator_run("browser");
  const fs::path page = write_report(dir);
  const fs::path work = fresh_dir("chromium");
  // the flags this machine needs: no sandbox as root, and no background
  // networking (the network is closed; see docs/report.md)
  const std::string chromium = std::string(FIVEBAR_CHROMIUM) +
                               " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
                               " --disable-component-update --disable-sync --disable-extensions --enable-logging=stderr --v=0"
                               " --user-data-dir=" + (work / "profile").string() + " --window-size=1100,2400 ";
  const std::string url = "file://" + fs::absolute(page).string();
  ASSERT_EQ(std::system(("timeout 120 " + chromium + "--dump-dom " + url + " > " + (work / "dom.html").string() + " 2> " +
                         (work / "dom.log").string()).c_str()), 0)
      << slurp(work / "dom.log");
  ASSERT_EQ(std::system(("timeout 120 " + chromium + "--screenshot=" + (work / "shot.png").string() + " " + url + " > /dev/null 2> " +
                         (work / "shot.log").string()).c_str()), 0)
      << slurp(work / "shot.log");

  // the page's script ran to its end and reported no error; the console stayed silent
  const std::string dom = slurp(work / "dom.html");
  EXPECT_THAT(dom, HasSubstr("data-animation=\"ready\""));
  EXPECT_THAT(dom, ::testing::Not(HasSubstr("data-js-error=")));
  for (const char* log : {"dom.log", "shot.log"}) {
    EXPECT_THAT(slurp(work / log), ::testing::Not(HasSubstr(":CONSOLE"))) << log;
  }

  // non-blank: the verdict banner, tables and curves put many colours on
  // a good part of the screen
  const Image img = read_png(work / "shot.png");
  ASSERT_EQ(img.width, 1100U);
  ASSERT_EQ(img.height, 2400U);
  std::size_t non_white = 0;
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i + 3 < img.rgba.size(); i += 4) {
    const unsigned char r = img.rgba[i], g = img.rgba[i + 1], b = img.rgba[i + 2];
    if (r < 245 || g < 245 || b < 245) ++non_white;
    colours.insert(static_cast<std::uint32_t>(r) << 16 | static_cast<std::uint32_t>(g) << 8 | b);
  }
  EXPECT_GT(static_cast<double>(non_white) / (img.width * img.height), 0.03);
  EXPECT_GT(colours.size(), 50U);
}

TEST(SweepPage, MapsEverySampleInItsOutcomesColourAndTabulatesTheSummary) {
  // 3 x 4 starts for two L, one of them unassemblable (q1 = 180 deg), plus
  // a random axis: the page's map cells, read back from the page, must count
  // each outcome as summary.json does (one sample per cell), and the table,
  // the fraction figure and the histogram must be there.
  const fs::path dir = fresh_dir("sweep");
  const validation::SweepSpec spec = validation::parse_sweep_text(R"(name: page
base:
  name: b
  initial: {q_deg: [90, 100]}
  target: {q_deg: [150, 160]}
  controller: {type: output_feedback, L: 20}
  simulation: {t_end: 0.05, output_dt: 0.005}
grid:
  - {path: controller.L, values: [5, 40]}
  - {path: "initial.q_deg[0]", values: [180, 80, 90]}
  - {path: "initial.q_deg[1]", values: [90, 100, 110, 120]}
random:
  - {path: controller.a, uniform: {low: 1.5, high: 2.5}}
count: 1
group_by: [controller.L]
)",
                                                                  "page.yaml", ".");
  validation::SweepRunOptions o;
  o.jobs = 2;
  const validation::SweepRunResult r = validation::run_sweep(spec, dir / "s", o);
  ASSERT_TRUE(r.complete);
  const fs::path page = write_sweep_report(dir / "s");
  const Xml xml(slurp(page));
  ASSERT_TRUE(xml.ok()) << page << " is not well-formed XML";
  EXPECT_EQ(xml.count("//h:table[@id='group-table']/h:tr"), 3);  // header and two groups
  for (const validation::Outcome oc : validation::kOutcomes) {
    const std::string name = validation::to_string(oc);
    const int want = r.summary.at("overall").at("counts").at(name).get<int>();
    EXPECT_EQ(xml.count("//s:rect[@class='outcome " + name + "']"), want) << name;
    if (want > 0) {
      EXPECT_EQ(xml.count("//s:rect[@class='outcome " + name + "' and @fill='" + outcome_colour(name) + "']"), want) << name;
    }
  }
  const int infeasible = r.summary.at("overall").at("counts").at("infeasible_start").get<int>();
  EXPECT_GE(infeasible, 2);  // q1 = 180 deg cannot be assembled with q2 = 90 or 100 deg
  EXPECT_EQ(r.summary.at("overall").at("n").get<int>(), 24 - infeasible);
  EXPECT_EQ(xml.count("//h:figure[@id='fraction']//s:circle"), 2);
  EXPECT_EQ(xml.count("//h:figure[@id='histogram-0']//s:rect"), 40);
  EXPECT_EQ(xml.count("//h:table[@id='worst-table']/h:tr"), 1 + std::min(20, 24 - infeasible));  // the judged samples, at most 20
}

}  // namespace
}  // namespace fivebar::report
