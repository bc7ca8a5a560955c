// `hoisted` is the uniform of material-rate values.
const hoisted: f32 = 1.0;
