//! TEMPORARY shim until the records branch lands (not committed).
#[derive(Debug, Clone)]
pub struct GroundMotion {
    pub name: String,
    pub dt: f64,
    pub accel: Vec<f64>,
    pub source: String,
}
impl GroundMotion {
    pub fn resolve(spec: &str) -> anyhow::Result<Self> {
        let text = match spec {
            "elcentro" => include_str!("../../../data/elcentro/RSN6_IMPVALL.I_I-ELC180-hor1.AT2"),
            _ => anyhow::bail!("shim"),
        };
        let accel = text
            .lines()
            .skip(4)
            .flat_map(|l| {
                l.split_whitespace()
                    .map(|v| v.parse::<f64>().unwrap() * mre_model::G)
                    .collect::<Vec<_>>()
            })
            .collect();
        Ok(Self {
            name: spec.into(),
            dt: 0.01,
            accel,
            source: String::new(),
        })
    }
    pub fn scaled(&self, f: f64) -> Result<Self, String> {
        let mut s = self.clone();
        s.accel.iter_mut().for_each(|a| *a *= f);
        Ok(s)
    }
    pub fn duration(&self) -> f64 {
        (self.accel.len() - 1) as f64 * self.dt
    }
}
