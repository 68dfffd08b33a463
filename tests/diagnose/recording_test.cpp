// Recording reader: header convention, validation errors (each an InputError naming the
// problem), phase spans, round trip, and the checks against a scenario.
#include "icedrill/diagnose/recording.h"

#include <gtest/gtest.h>

#include "icedrill/core/error.h"
#include "icedrill/diagnose/scenario_view.h"

namespace icedrill::diagnose {
namespace {

Recording parse(const std::string& text) {
  return parse_recording(core::parse_csv(text, "rec.csv"));
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Recording, ReadsBothHeaderConventionsAndPhases) {
  const Recording r = parse(
      "time_s,bit_c,sample [degC],phase\n"
      "0,-115,-180,drill\n"
      "0.5,-114.5,-179.9,drill\n"
      "1.0,-114,-179.8,dwell\n"
      "1.5,-113.9,-179.7,dwell\n");
  ASSERT_EQ(r.size(), 4u);
  ASSERT_EQ(r.sensors.size(), 2u);
  EXPECT_EQ(r.sensors[0].name, "bit");
  EXPECT_EQ(r.sensors[1].name, "sample");
  EXPECT_DOUBLE_EQ(r.find("sample")->values_c[2], -179.8);
  EXPECT_DOUBLE_EQ(r.median_step(), 0.5);
  const auto spans = r.phase_spans();
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_EQ(spans[1].name, "dwell");
  EXPECT_EQ(spans[1].first, 2u);
  EXPECT_EQ(spans[1].last, 3u);
}

TEST(Recording, AcceptsDegreeSignAndTimeWithBracketUnit) {
  const Recording r = parse(
      "time [s],bit [\xc2\xb0"
      "C]\n0,1\n1,2\n2,3\n");
  EXPECT_EQ(r.sensors[0].name, "bit");
  EXPECT_EQ(r.phase_spans().front().name, "all");
}

TEST(Recording, RoundTripsThroughCanonicalCsv) {
  const Recording r = parse("time_s,bit [degC],phase\n0,-1.25,a\n1,-1.5,a\n2,-1.75,b\n");
  const Recording back = parse(to_csv(r));
  EXPECT_EQ(back.time_s, r.time_s);
  EXPECT_EQ(back.sensors[0].values_c, r.sensors[0].values_c);
  EXPECT_EQ(back.phase, r.phase);
}

TEST(Recording, RejectsNonMonotonicAndDuplicateTimes) {
  EXPECT_NE(error_of("time_s,bit_c\n0,1\n2,1\n1,1\n").find("non-monotonic time 1 s"),
            std::string::npos);
  const std::string dup = error_of("time_s,bit_c\n0,1\n1,1\n1,1\n");
  EXPECT_NE(dup.find("duplicate time 1 s"), std::string::npos) << dup;
  EXPECT_NE(dup.find("rec.csv:4"), std::string::npos) << dup;
}

TEST(Recording, RejectsNonNumericSensorCell) {
  const std::string e = error_of("time_s,bit_c\n0,1\n1,warm\n2,3\n");
  EXPECT_NE(e.find("'warm'"), std::string::npos) << e;
  EXPECT_NE(e.find("bit_c"), std::string::npos) << e;
  EXPECT_NE(e.find("rec.csv:3"), std::string::npos) << e;
  EXPECT_NE(error_of("time_s,bit_c\n0,1\n1,\n2,3\n").find("not a finite number"),
            std::string::npos);
}

TEST(Recording, RejectsUnitsThatAreNotCelsius) {
  for (const char* header : {"bit [K]", "bit_k", "bit [degF]", "bit_f", "bit_mv"}) {
    const std::string e = error_of(std::string("time_s,") + header + "\n0,1\n1,2\n2,3\n");
    EXPECT_NE(e.find("is not degrees Celsius"), std::string::npos) << header << ": " << e;
  }
  EXPECT_NE(error_of("time_s,bit\n0,1\n1,2\n2,3\n").find("carries no unit"), std::string::npos);
  EXPECT_NE(error_of("time_ms,bit_c\n0,1\n1,2\n2,3\n").find("not in seconds"), std::string::npos);
  EXPECT_NE(error_of("time_s,bit_c\n0,-300\n1,2\n2,3\n").find("below absolute zero"),
            std::string::npos);
}

TEST(Recording, RejectsStructuralProblems) {
  EXPECT_NE(error_of("bit_c\n1\n2\n3\n").find("no time column"), std::string::npos);
  EXPECT_NE(error_of("time_s,phase\n0,a\n1,a\n2,a\n").find("no sensor column"), std::string::npos);
  EXPECT_NE(error_of("time_s,bit_c,bit [degC]\n0,1,1\n1,1,1\n2,1,1\n").find("appears twice"),
            std::string::npos);
  EXPECT_NE(error_of("time_s,bit_c\n0,1\n1,1\n").find("give at least 3 rows"), std::string::npos);
  EXPECT_NE(error_of("time_s,bit_c\n0,1\n1,1\n2,1\n5,1\n6,1\n").find("median step"),
            std::string::npos);
  EXPECT_NE(error_of("time_s,bit_c,phase\n0,1,a\n1,1,\n2,1,a\n").find("empty phase"),
            std::string::npos);
  EXPECT_NE(error_of("time_s,2bit_c\n0,1\n1,1\n2,1\n").find("not valid"), std::string::npos);
}

ScenarioSensors scenario(double duration) {
  return scenario_sensors(core::parse_json(R"({"protocol": {"phases": [
      {"name": "drill", "duration_s": )" + std::to_string(duration / 2) +
                                           R"(}, {"name": "dwell", "duration_s": )" +
                                           std::to_string(duration / 2) + R"(}]},
      "drill": {"elements": 4}})"),
                          "s.json");
}

TEST(Recording, ScenarioViewListsSensorsAndDuration) {
  const ScenarioSensors s = scenario(80);
  EXPECT_DOUBLE_EQ(s.duration_s, 80.0);
  EXPECT_NE(std::find(s.sensors.begin(), s.sensors.end(), "element_3"), s.sensors.end());
  EXPECT_EQ(std::find(s.sensors.begin(), s.sensors.end(), "element_4"), s.sensors.end());
  EXPECT_THROW(scenario_sensors(core::parse_json(R"({"protocol": {}})"), "s.json"),
               core::InputError);
}

TEST(Recording, RejectsRecordingLongerThanScenarioOrUnknownSensor) {
  const Recording ok = parse("time_s,bit_c,sample_c\n0,1,1\n1,1,1\n2,1,1\n");
  EXPECT_NO_THROW(check_against_scenario(ok, scenario(2.0)));
  try {
    check_against_scenario(ok, scenario(1.0));
    ADD_FAILURE() << "no error for a recording longer than the scenario";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("longer than the scenario's 1 s"), std::string::npos)
        << e.what();
  }
  const Recording odd = parse("time_s,bit_c,thermistor_c\n0,1,1\n1,1,1\n2,1,1\n");
  try {
    check_against_scenario(odd, scenario(2.0));
    ADD_FAILURE() << "no error for an unknown sensor";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sensor 'thermistor'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace icedrill::diagnose
