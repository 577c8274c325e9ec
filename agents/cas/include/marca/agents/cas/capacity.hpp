// Compile-time capacities of the Common Agent Structure. Every table of a CAS
// agent is sized here; docs/cas.md explains how the numbers were chosen.
#pragma once

#include <cstddef>

namespace marca::agents::cas {

inline constexpr std::size_t kSkbFacts = 64;          // facts in one SKB
inline constexpr std::size_t kSkbTerms = 32;          // distinct action/proposition terms
inline constexpr std::size_t kTermNodes = 32;         // nodes per stored term
inline constexpr std::size_t kTermArenaBytes = 256;   // text/number bytes per stored term
inline constexpr std::size_t kMaxModalDepth = 4;      // B_i B_j D_i ... layers in a fact
inline constexpr std::size_t kEventQueue = 32;        // pending SKB events
inline constexpr std::size_t kConversations = 8;      // open conversations (both roles)
inline constexpr std::size_t kRetrySlots = 4;         // messages waiting for a full peer inbox
inline constexpr std::size_t kMaxSendRetries = 3;     // steps a refused message is retried
inline constexpr std::size_t kInboxPerStep = 4;       // messages drained per step
inline constexpr std::size_t kEventsPerStep = 32;     // events processed per step
inline constexpr std::size_t kSkillUnits = 4;         // skill units per agent
inline constexpr std::size_t kParkedActions = 4;      // actions waiting for World Modeller data
inline constexpr std::size_t kSubgoals = 8;           // desire -> intention links
inline constexpr std::size_t kSelectorLog = 16;       // Smart Selector decisions kept
inline constexpr std::size_t kBridgeLog = 16;         // refused sends / bad input kept
inline constexpr std::size_t kSelectorFeatures = 8;   // discrete state features
inline constexpr std::size_t kSkbJournal = 32;        // SKB changes kept for the host's log
inline constexpr std::size_t kJournalTermChars = 80;  // term text kept per journal entry
inline constexpr std::size_t kReasonChars = 64;       // failure/refuse reason copied per term slot
// Worst case of SKB events one incoming message can cause; the inbox is only
// drained while this much room is left, so a burst of messages waits in the
// bus instead of overflowing the event queue.
inline constexpr std::size_t kEventsPerMessage = 6;

}  // namespace marca::agents::cas
