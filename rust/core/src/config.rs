//! The parameter schema: serde structs mirroring the sections of
//! `python/helitow/data/default.toml` that the core reads, field for field, and the one
//! place where the core's parameter structs are built from them (derived quantities
//! included: the cable damping, the blades' mass and CG taken out of the fuselage, the
//! inertia tensor, the suspension point about the fuselage CG).
//!
//! Every struct denies unknown fields and has no defaults, so a key present on one side
//! only fails loudly. Validation (ranges, finiteness) is Python's (`helitow/config.py`);
//! the constructors here only build. The Python package sends the configuration as JSON
//! (`Config.core_json()`); the tests load the packaged TOML ([`CoreConfig::packaged`]).
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::cable::{CableParams, DragModel, Env};
use crate::heli::airframe::{
    station_to_body, AirframeGeometry, AirframeParams, AirframeTables, StabSchedule, A1_BREAKPOINTS,
};
use crate::heli::main_rotor::{MainRotorParams, Quadrature, SectionAero};
use crate::heli::model::{HeliConsts, HeliParams, N_BLADES};
use crate::heli::tables::{Airfoil, Table1, Table2, SC1095_MACH};
use crate::heli::tail_rotor::TailRotorParams;
use crate::math::{M3, V3};
use crate::sm2::Sm2Params;
use crate::sonar::{SonarParams, Surface as SonarSurface, SurfaceKind};
use crate::winch::WinchLimits;

type Vec3 = [f64; 3];

/// `[environment]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    pub gravity: f64,
    pub air_density: f64,
    pub water_density: f64,
    pub current: Vec3,
    pub wind: Vec3,
    pub speed_of_sound: f64,
    /// For the engines' power available (Python's verdict), not the aerodynamics.
    pub isa_deviation: f64,
    pub pressure_altitude: f64,
}

/// `[cable]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Cable {
    pub length: f64,
    pub n_elements: usize,
    pub diameter: f64,
    pub mass_per_length: f64,
    pub axial_stiffness: f64,
    pub damping_ratio: f64,
    pub drag_coefficient: f64,
    pub drag_model: DragModel,
    pub air_drag: bool,
    /// Read by Python's verdict.
    pub breaking_strength: f64,
}

/// One `[[sonar.surface]]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    pub name: String,
    pub kind: SurfaceKind,
    pub position: Vec3,
    pub area: f64,
    pub aspect_ratio: f64,
}

/// `[sonar]`. `inertia` is the full 3 × 3 tensor (Python expands a given diagonal).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sonar {
    pub mass: f64,
    pub inertia: [Vec3; 3],
    pub length: f64,
    pub diameter: f64,
    pub volume: f64,
    pub joint: Vec3,
    pub wing_incidence: f64,
    pub body_drag_coefficient: f64,
    pub surface_cd0: f64,
    pub lift_slope: f64,
    pub oswald: f64,
    pub stall_angle: f64,
    pub stall_blend: f64,
    pub surface: Vec<Surface>,
}

/// `[helicopter.main_rotor]`. The tables are file names, resolved by [`TableDirs`].
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MainRotor {
    pub radius: f64,
    pub omega: f64,
    pub chord: f64,
    pub hinge_offset: f64,
    pub root_cutout: f64,
    pub tip_loss: f64,
    pub blade_mass: f64,
    pub s_beta: f64,
    pub i_beta: f64,
    pub shaft_tilt: f64,
    pub hub_station: Vec3,
    pub swashplate_phase: f64,
    pub inflow_m11: f64,
    pub induced_factor: f64,
    pub profile_drag_increment: f64,
    pub quadrature: QuadratureKind,
    pub n_stations: usize,
    pub twist_table: String,
    pub airfoil_cl_table: String,
    pub airfoil_cd_table: String,
    pub airfoil_360_table: String,
}

/// The spanwise quadrature of `[helicopter.main_rotor] quadrature`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum QuadratureKind {
    Gauss,
    EqualArea,
}

/// `[helicopter.tail_rotor]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TailRotor {
    pub radius: f64,
    pub omega: f64,
    pub solidity: f64,
    pub lift_slope: f64,
    pub tip_loss: f64,
    pub twist: f64,
    pub delta3: f64,
    pub cant: f64,
    pub hub_station: Vec3,
    pub cd0: f64,
    pub cd1: f64,
    pub cd2: f64,
    pub k_beta: f64,
    pub rigging_bias: f64,
    pub blockage_hover: f64,
    pub blockage_speed_kt: f64,
    pub rotation_sign: f64,
    pub inflow_m: f64,
}

/// `[helicopter.airframe]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Airframe {
    pub fuselage_ref_station: Vec3,
    pub stab_station: Vec3,
    pub stab_area: f64,
    pub fin_station: Vec3,
    pub fin_area: f64,
    pub hub_drag_area: f64,
    pub stab_schedule: bool,
    pub stab_fixed_incidence: f64,
    pub tables: String,
}

/// `[helicopter.limits]` (read by the Python trim and inverse simulation; carried here so
/// that the schema is the whole section).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    pub collective_root: [f64; 2],
    pub lateral_cyclic: [f64; 2],
    pub longitudinal_cyclic: [f64; 2],
    pub tail_rotor: [f64; 2],
    pub transmission_power: f64,
}

/// `[helicopter.engines]` (read by Python's verdict).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Engines {
    pub count: usize,
    pub rated_power: f64,
    pub temperature_lapse: f64,
}

/// `[helicopter]`: `mass` is the whole aircraft, blades included.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Helicopter {
    pub mass: f64,
    pub cg_station: Vec3,
    pub inertia: Vec3,
    pub ixz: f64,
    pub suspension_point: Vec3,
    pub collective_range: [f64; 2],
    pub main_rotor: MainRotor,
    pub tail_rotor: TailRotor,
    pub airframe: Airframe,
    pub limits: Limits,
    pub engines: Engines,
}

/// `[winch]`: the winch at the suspension point ([`crate::winch`]).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Winch {
    pub max_rate: f64,
    pub max_acceleration: f64,
    pub min_length: f64,
    pub max_length: f64,
}

impl Winch {
    pub fn limits(&self) -> WinchLimits {
        WinchLimits {
            max_rate: self.max_rate,
            max_acceleration: self.max_acceleration,
            min_length: self.min_length,
            max_length: self.max_length,
        }
    }
}

/// The sections of the configuration the core reads.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CoreConfig {
    pub environment: Environment,
    pub cable: Cable,
    pub sonar: Sonar,
    pub helicopter: Helicopter,
    pub winch: Winch,
}

/// The packaged configuration file.
pub const DEFAULT_TOML: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../python/helitow/data/default.toml"
));

/// The packaged data folder (the UH-60A tables sit in its `uh60/`).
pub fn packaged_data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../python/helitow/data")
}

/// The core's sections of a TOML document shaped like `default.toml` (the other
/// sections are left to Python).
#[derive(Deserialize)]
struct TomlDocument {
    environment: Environment,
    cable: Cable,
    sonar: TomlSonar,
    helicopter: Helicopter,
    winch: Winch,
}

/// `[sonar]` as the TOML gives it: the inertia may be the diagonal.
#[derive(Deserialize)]
#[serde(untagged)]
enum TomlInertia {
    Diagonal(Vec3),
    Full([Vec3; 3]),
}

#[derive(Deserialize)]
struct TomlSonar {
    inertia: TomlInertia,
    #[serde(flatten)]
    rest: serde_json::Map<String, serde_json::Value>,
}

impl CoreConfig {
    /// From the JSON `Config.core_json()` sends.
    pub fn from_json(text: &str) -> Result<Self, String> {
        serde_json::from_str(text).map_err(|e| format!("core configuration: {e}"))
    }

    /// Serialise back (for the schema round-trip test).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("the schema serialises")
    }

    /// From a TOML document shaped like `default.toml` (the inertia of the sonar may be
    /// the diagonal, as there). For the Rust tests and benchmarks.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let doc: TomlDocument = toml::from_str(text).map_err(|e| e.to_string())?;
        let inertia = match doc.sonar.inertia {
            TomlInertia::Full(m) => m,
            TomlInertia::Diagonal(d) => [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]],
        };
        let mut sonar = doc.sonar.rest;
        sonar.insert("inertia".into(), serde_json::json!(inertia));
        let sonar: Sonar = serde_json::from_value(serde_json::Value::Object(sonar))
            .map_err(|e| format!("sonar: {e}"))?;
        Ok(CoreConfig {
            environment: doc.environment,
            cable: doc.cable,
            sonar,
            helicopter: doc.helicopter,
            winch: doc.winch,
        })
    }

    /// The packaged `default.toml`.
    pub fn packaged() -> Self {
        Self::from_toml(DEFAULT_TOML).expect("the packaged default.toml matches the schema")
    }

    /// Environment of the right-hand sides.
    pub fn env(&self) -> Env {
        Env {
            gravity: self.environment.gravity,
            rho_air: self.environment.air_density,
            rho_water: self.environment.water_density,
        }
    }

    /// Cable + sonar parameters (SM2).
    pub fn sm2_params(&self) -> Result<Sm2Params, String> {
        Ok(Sm2Params {
            env: self.env(),
            cable: self.cable.params(),
            sonar: self.sonar.params()?,
        })
    }

    /// UH-60A parameters (SM1) with the tables read from `dirs`.
    pub fn heli_params(&self, dirs: &TableDirs) -> Result<HeliParams<Airfoil>, String> {
        Ok(self.uh60(dirs)?.params)
    }

    /// The UH-60A of this configuration with its tables read from `dirs` (once).
    pub fn uh60(&self, dirs: &TableDirs) -> Result<Uh60, String> {
        let h = &self.helicopter;
        let t = Uh60Tables::read(h, dirs)?;
        let params = h.params(&self.environment, &t.twist, t.airframe, t.airfoil)?;
        Ok(Uh60 {
            params,
            split: h.mass_split(),
            twist: t.twist,
        })
    }
}

impl Cable {
    /// The cable with its damping C_vd = ζ ℓ0 √(EA m′).
    pub fn params(&self) -> CableParams {
        CableParams {
            length: self.length,
            n_elements: self.n_elements,
            diameter: self.diameter,
            mass_per_length: self.mass_per_length,
            axial_stiffness: self.axial_stiffness,
            damping: CableParams::damping_from_ratio(
                self.damping_ratio,
                self.length,
                self.n_elements,
                self.axial_stiffness,
                self.mass_per_length,
            ),
            drag_coefficient: self.drag_coefficient,
            drag_model: self.drag_model,
            air_drag: self.air_drag,
        }
    }
}

impl Sonar {
    /// The sonar with its inverse inertia (an error if singular).
    pub fn params(&self) -> Result<SonarParams, String> {
        let inertia = M3::from_fn(|i, j| self.inertia[i][j]);
        let inertia_inv = inertia
            .try_inverse()
            .ok_or_else(|| "sonar.inertia is singular".to_string())?;
        let surfaces = self
            .surface
            .iter()
            .map(|s| SonarSurface {
                position: V3::from(s.position),
                area: s.area,
                aspect_ratio: s.aspect_ratio,
                kind: s.kind,
            })
            .collect();
        Ok(SonarParams {
            mass: self.mass,
            inertia,
            inertia_inv,
            volume: self.volume,
            diameter: self.diameter,
            joint: V3::from(self.joint),
            body_cd: self.body_drag_coefficient,
            cd0: self.surface_cd0,
            lift_slope: self.lift_slope,
            oswald: self.oswald,
            stall_angle: self.stall_angle,
            stall_blend: self.stall_blend,
            surfaces,
        })
    }
}

/// The UH-60A parameters with the derived quantities the Python side reads.
pub struct Uh60 {
    pub params: HeliParams<Airfoil>,
    pub split: MassSplit,
    /// The main-rotor twist table, r/R and degrees from the root.
    pub twist: Table1,
}

/// The mass split of the helicopter: the blades are carried by their own dynamics, so the
/// rigid body is the rest of the aircraft, with its own CG.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassSplit {
    /// Mass of the non-rotating part [kg]: the whole aircraft less the blades.
    pub fuselage_mass: f64,
    /// Its CG (FS, WL, BL) [in]: the blades' mass removed at the hub (their
    /// azimuth-averaged CG lies on the shaft).
    pub fuselage_cg_station: Vec3,
}

impl Helicopter {
    /// The fuselage mass and CG.
    pub fn mass_split(&self) -> MassSplit {
        let mb = N_BLADES as f64 * self.main_rotor.blade_mass;
        let mf = self.mass - mb;
        let (cg, hub) = (self.cg_station, self.main_rotor.hub_station);
        MassSplit {
            fuselage_mass: mf,
            fuselage_cg_station: [0, 1, 2].map(|i| (self.mass * cg[i] - mb * hub[i]) / mf),
        }
    }

    /// The suspension point r_JB in body axes from the fuselage CG [m] (the
    /// configuration gives it from the aircraft CG).
    pub fn suspension_point(&self) -> V3 {
        let cgf = self.mass_split().fuselage_cg_station;
        V3::from(self.suspension_point) + station_to_body(self.cg_station, cgf)
    }

    /// The fuselage inertia tensor (Ixx, Iyy, Izz, Ixz) [kg m²].
    pub fn inertia_tensor(&self) -> M3 {
        let [ixx, iyy, izz] = self.inertia;
        let ixz = self.ixz;
        M3::new(ixx, 0.0, -ixz, 0.0, iyy, 0.0, -ixz, 0.0, izz)
    }

    /// The SM1 parameters from this section, the twist and airframe tables it names and a
    /// blade-section model (the SC1095 [`Airfoil`] of its tables, or another for tests).
    pub fn params<A: SectionAero>(
        &self,
        env: &Environment,
        twist: &Table1,
        airframe_tables: AirframeTables,
        section: A,
    ) -> Result<HeliParams<A>, String> {
        let split = self.mass_split();
        let cg = split.fuselage_cg_station;
        let inertia = self.inertia_tensor();
        let inertia_inv = inertia
            .try_inverse()
            .ok_or_else(|| "helicopter.inertia is singular".to_string())?;
        let a = &self.airframe;
        let geo = AirframeGeometry {
            cg,
            fuselage_ref: a.fuselage_ref_station,
            stabilator: a.stab_station,
            stabilator_area: a.stab_area,
            fin: a.fin_station,
            fin_area: a.fin_area,
            hub: self.main_rotor.hub_station,
            hub_drag_area: a.hub_drag_area,
        };
        let mut schedule = StabSchedule::genhel();
        if !a.stab_schedule {
            schedule.fixed = Some(a.stab_fixed_incidence.to_degrees());
        }
        let airframe = AirframeParams::uh60(airframe_tables, &geo, schedule)
            .map_err(|e| format!("helicopter.airframe.tables: {e}"))?;
        Ok(HeliParams {
            gravity: env.gravity,
            rho: env.air_density,
            fuselage_mass: split.fuselage_mass,
            inertia,
            inertia_inv,
            rotor: self.main_rotor.params(env, cg, twist),
            airfoil: section,
            tail: self.tail_rotor.params(cg),
            airframe,
            suspension_point: self.suspension_point(),
            collective_range: (self.collective_range[0], self.collective_range[1]),
            aero: true,
            consts: HeliConsts::UNSET,
        }
        .derived())
    }
}

impl MainRotor {
    /// The main rotor about the body origin `cg` (FS, WL, BL) [in], with its stations.
    pub fn params(&self, env: &Environment, cg: Vec3, twist: &Table1) -> MainRotorParams {
        let quadrature = match self.quadrature {
            QuadratureKind::Gauss => Quadrature::Gauss(self.n_stations),
            QuadratureKind::EqualArea => Quadrature::EqualArea(self.n_stations),
        };
        MainRotorParams {
            radius: self.radius,
            omega: self.omega,
            chord: self.chord,
            hinge_offset: self.hinge_offset,
            blade_mass: self.blade_mass,
            s_beta: self.s_beta,
            i_beta: self.i_beta,
            shaft_tilt: self.shaft_tilt,
            hub: station_to_body(self.hub_station, cg),
            swashplate_phase: self.swashplate_phase,
            speed_of_sound: env.speed_of_sound,
            m11: self.inflow_m11,
            induced_factor: self.induced_factor,
            profile_drag_increment: self.profile_drag_increment,
            stations: MainRotorParams::stations(
                self.radius,
                self.hinge_offset,
                self.root_cutout,
                self.tip_loss,
                quadrature,
                &|r| twist.eval(0, r).to_radians(),
            ),
        }
    }
}

impl TailRotor {
    /// The tail rotor about the body origin `cg` (FS, WL, BL) [in].
    pub fn params(&self, cg: Vec3) -> TailRotorParams {
        TailRotorParams {
            radius: self.radius,
            omega: self.omega,
            solidity: self.solidity,
            lift_slope: self.lift_slope,
            tip_loss: self.tip_loss,
            twist: self.twist,
            delta3: self.delta3,
            cant: self.cant,
            position: station_to_body(self.hub_station, cg),
            cd0: self.cd0,
            cd1: self.cd1,
            cd2: self.cd2,
            k_beta: self.k_beta,
            rigging_bias: self.rigging_bias,
            blockage_hover: self.blockage_hover,
            blockage_speed_kt: self.blockage_speed_kt,
            rotation_sign: self.rotation_sign,
            apparent_mass: self.inflow_m,
        }
    }
}

/// Where relative table names are looked up, in order (as `helitow.uh60` did: the
/// configuration file's folder, then the packaged data folder); absolute names are used
/// as they are.
#[derive(Debug, Clone, Default)]
pub struct TableDirs(pub Vec<PathBuf>);

impl TableDirs {
    /// The packaged data folder alone.
    pub fn packaged() -> Self {
        TableDirs(vec![packaged_data_dir()])
    }

    /// The first existing `dir/name` (or `name` if absolute); else the last candidate.
    pub fn resolve(&self, name: &str) -> PathBuf {
        let p = Path::new(name);
        if p.is_absolute() {
            return p.to_path_buf();
        }
        let cands: Vec<PathBuf> = self.0.iter().map(|d| d.join(name)).collect();
        cands
            .iter()
            .find(|c| c.exists())
            .or(cands.last())
            .cloned()
            .unwrap_or_else(|| p.to_path_buf())
    }

    /// Read and parse one header-less CSV table; errors name the key and the file.
    pub fn csv(&self, key: &str, name: &str) -> Result<Csv, String> {
        let path = self.resolve(name);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!(
                "{key}: cannot read table {name:?} ({}): {e}",
                path.display()
            )
        })?;
        Csv::parse(&text).map_err(|e| format!("{key}: table {name:?}: {e}"))
    }
}

/// A header-less CSV table: row-major values.
#[derive(Debug, Clone, PartialEq)]
pub struct Csv {
    pub data: Vec<f64>,
    pub nrows: usize,
    pub ncols: usize,
}

impl Csv {
    /// Every field a finite number, every row as long as the first.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut out = Csv {
            data: Vec::new(),
            nrows: 0,
            ncols: 0,
        };
        for (k, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            let row = line
                .split(',')
                .map(|f| f.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
                .collect::<Option<Vec<f64>>>()
                .ok_or_else(|| format!("line {}: a field is not a finite number", k + 1))?;
            if out.nrows == 0 {
                out.ncols = row.len();
            } else if row.len() != out.ncols {
                return Err(format!(
                    "line {}: {} fields, not {}",
                    k + 1,
                    row.len(),
                    out.ncols
                ));
            }
            out.data.extend(row);
            out.nrows += 1;
        }
        Ok(out)
    }

    pub fn table1(&self) -> Result<Table1, String> {
        Table1::from_flat(self.nrows, self.ncols, &self.data)
    }

    pub fn table2(&self, y: &[f64]) -> Result<Table2, String> {
        Table2::from_flat(self.nrows, self.ncols, &self.data, y)
    }
}

/// The UH-60A tables a [`Helicopter`] names, read once.
#[derive(Debug, Clone)]
pub struct Uh60Tables {
    pub twist: Table1,
    pub airfoil: Airfoil,
    pub airframe: AirframeTables,
}

impl Uh60Tables {
    /// Read the 17 CSV files of `h` (main-rotor tables and `airframe.tables/…`).
    pub fn read(h: &Helicopter, dirs: &TableDirs) -> Result<Self, String> {
        let r = &h.main_rotor;
        let mr =
            |field: &str, name: &str| dirs.csv(&format!("helicopter.main_rotor.{field}"), name);
        let twist = mr("twist_table", &r.twist_table)?.table1()?;
        let cz = mr("airfoil_cl_table", &r.airfoil_cl_table)?;
        let cx = mr("airfoil_cd_table", &r.airfoil_cd_table)?;
        let full = mr("airfoil_360_table", &r.airfoil_360_table)?;
        let airfoil = Airfoil::new(
            cz.table2(&SC1095_MACH)?,
            cx.table2(&SC1095_MACH)?,
            full.table1()?,
        )
        .map_err(|e| format!("helicopter.main_rotor airfoil tables: {e}"))?;
        let folder = &h.airframe.tables;
        let csv = |file: &str| {
            dirs.csv(
                &format!("helicopter.airframe.tables ({file})"),
                &format!("{folder}/{file}"),
            )
        };
        let t1 = |file: &str| csv(file)?.table1();
        let t2 = |file: &str| csv(file)?.table2(&A1_BREAKPOINTS);
        let airframe = AirframeTables {
            fus_alpha: t1("uh60_aero_fuselage_alfwf.csv")?,
            fus_psi: t1("uh60_aero_fuselage_psiwf.csv")?,
            fus_psi_lift: t1("uh60_aero_fuselage_psiwf2.csv")?,
            fus_ekx: t2("uh60_fuselage_chipmr_ekxwf.csv")?,
            fus_ekz: t2("uh60_fuselage_chipmr_ekzwf.csv")?,
            stab_coef: t1("uh60_aero_stab_h.csv")?,
            stab_eta: t1("uh60_stab_h_press_loss.csv")?,
            stab_eps: t1("uh60_stab_h_f_downwash.csv")?,
            stab_ekx: t2("uh60_stab_h_mr_inplane.csv")?,
            stab_ekz: t2("uh60_stab_h_mr_downwash.csv")?,
            fin_coef: t1("uh60_aero_stab_v.csv")?,
            fin_eta: t1("uh60_stab_v_press_loss.csv")?,
            fin_sidewash: t1("uh60_stab_v_f_sidewash.csv")?,
        };
        Ok(Uh60Tables {
            twist,
            airfoil,
            airframe,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_packaged_configuration_round_trips_through_json() {
        let c = CoreConfig::packaged();
        assert_eq!(CoreConfig::from_json(&c.to_json()).unwrap(), c);
        assert_eq!(c.sonar.inertia[1][1], 150.0);
        assert_eq!(c.sonar.surface.len(), 5);
    }

    #[test]
    fn unknown_and_missing_keys_fail_naming_the_key() {
        let mut v: serde_json::Value =
            serde_json::from_str(&CoreConfig::packaged().to_json()).unwrap();
        v["cable"]["stiffness"] = serde_json::json!(1.0);
        let e = CoreConfig::from_json(&v.to_string()).unwrap_err();
        assert!(e.contains("unknown field `stiffness`"), "{e}");
        let obj = v["cable"].as_object_mut().unwrap();
        obj.remove("stiffness");
        obj.remove("diameter");
        let e = CoreConfig::from_json(&v.to_string()).unwrap_err();
        assert!(e.contains("missing field `diameter`"), "{e}");
    }

    #[test]
    fn the_mass_split_removes_the_blades_at_the_hub() {
        let h = CoreConfig::packaged().helicopter;
        let s = h.mass_split();
        assert_eq!(s.fuselage_mass, h.mass - 4.0 * h.main_rotor.blade_mass);
        // the moment of the parts about any station is that of the whole
        for i in 0..3 {
            let mb = h.mass - s.fuselage_mass;
            let whole = h.mass * h.cg_station[i];
            let parts =
                s.fuselage_mass * s.fuselage_cg_station[i] + mb * h.main_rotor.hub_station[i];
            assert!((whole - parts).abs() < 1e-9 * whole.abs().max(1.0));
        }
    }

    #[test]
    fn the_packaged_tables_build_the_helicopter() {
        let p = CoreConfig::packaged()
            .heli_params(&TableDirs::packaged())
            .unwrap();
        assert!(p.fuselage_mass > 6000.0 && p.rotor.stations.len() >= 8);
        let e = CoreConfig::packaged()
            .heli_params(&TableDirs(vec!["/nonexistent".into()]))
            .err()
            .expect("no tables there");
        assert!(e.contains("helicopter.main_rotor.twist_table"), "{e}");
    }
}
