"""The AeHRL networks: embedding -> encoder -> intra-option policy, composed by the policy over options."""
