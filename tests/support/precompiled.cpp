// The translation unit that makes the tests' precompiled header (tests/support/precompiled.h).
