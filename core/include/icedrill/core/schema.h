// The versions of every file format icedrill reads and writes. A reader accepts exactly its
// version; bumping one is a deliberate, documented change (docs/<format>.md).
#pragma once

namespace icedrill::core::schema {

inline constexpr int kFactors = 1;    // docs/factors.md
inline constexpr int kDesign = 1;     // design JSON output
inline constexpr int kScenario = 1;   // docs/scenario.md
inline constexpr int kModel = 1;      // docs/model.md
inline constexpr int kRunFile = 1;    // docs/run-file.md (/meta attribute)
inline constexpr int kMap = 1;        // docs/campaign.md
inline constexpr int kRecording = 1;  // docs/recording.md

}  // namespace icedrill::core::schema
