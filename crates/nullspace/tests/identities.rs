//! Identities on random models with fixed seeds.
