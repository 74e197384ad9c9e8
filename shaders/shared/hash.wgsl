// Stateless hashes: u32 in, u32 / [0,1) float out. Mirror of src/groom/rng.rs (pcg_hash, strand_hash, unit_f32); keep in sync.

fn pcg_hash(x: u32) -> u32 {
    let state = x * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

fn strand_hash(seed: u32, guide: u32, strand: u32, salt: u32) -> u32 {
    return pcg_hash(seed ^ pcg_hash(guide ^ pcg_hash(strand ^ pcg_hash(salt))));
}

fn unit_f32(bits: u32) -> f32 {
    return f32(bits >> 8u) * (1.0 / 16777216.0);
}
