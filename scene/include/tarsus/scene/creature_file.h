#pragma once
// Creature files (assets/creatures/*.json): JSON ⇄ loco::CreatureDesc. The schema is
// documented field by field in docs/file-formats.md. In files, lengths are meters and
// angles are degrees (`min_deg`); in the struct, radians.
//
// A symmetric pair is written once with `"mirror": true` (or `"mirror": "L1"` to name
// the copy) and loads as two legs, the given one followed by loco::mirrorLeg of it.
// Saving writes that compact form back wherever a leg is followed by its exact mirror
// image, so load(save(x)) == x for every valid description.
//
// Loading checks the syntax and every field at its JSON path, then runs
// loco::validateCreature for the semantic checks; all errors are one line prefixed
// with the file name, e.g.
//   assets/creatures/spider.json: legs[3].segments[1].length: must be > 0, got -2

#include <string>
#include <string_view>

#include "tarsus/core/result.h"
#include "tarsus/scene/json_file.h"
#include "tarsus/locomotion/morphology.h"

namespace tarsus::scene {

/// Parses creature JSON text. `label` names the source in messages (usually the file
/// path); when the file has no "name", the label's stem is used. Unknown keys and
/// repaired values are reported through `warnings` (see emitWarning).
Result<loco::CreatureDesc> parseCreature(std::string_view json_text, const std::string& label,
                                         Warnings* warnings = nullptr);
/// Reads and parses a creature file (at most kMaxJsonFileBytes).
Result<loco::CreatureDesc> loadCreature(const std::string& path, Warnings* warnings = nullptr);

/// The file text of a description (pretty JSON, mirrored pairs compact, final newline).
std::string creatureToJson(const loco::CreatureDesc& desc);
/// Saves atomically. The text is parsed back before anything is written: a description
/// that would not load again (invalid, non-finite) is refused with that error, and the
/// old file stays as it was.
Status saveCreature(const loco::CreatureDesc& desc, const std::string& path);

/// The name a mirrored leg gets by default: a leading R/L (or r/l) swapped ("R1" → "L1",
/// "right_front" → "left_front"), otherwise the name with "_mirror" appended.
std::string mirroredLegName(const std::string& name);

/// Field-by-field equality (floats compared with ==), for round-trip checks and for
/// detecting mirrored pairs when saving.
bool sameLeg(const loco::LegDesc& a, const loco::LegDesc& b);
bool sameCreature(const loco::CreatureDesc& a, const loco::CreatureDesc& b);

}  // namespace tarsus::scene
