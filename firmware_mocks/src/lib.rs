//! A mock Marlin printer. It parses the bytes it receives itself and shares no
//! code with shellprint, so it checks the sender independently.
