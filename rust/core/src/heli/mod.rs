//! Sub-model SM1: the UH-60A helicopter (seed §2.1), GenHel-type, 25 states.
pub mod airframe;
pub mod fixture;
pub mod main_rotor;
pub mod model;
pub mod tables;
pub mod tail_rotor;

impl main_rotor::SectionAero for tables::Airfoil {
    #[inline(always)]
    fn cl_cd(&self, alpha: f64, mach: f64) -> (f64, f64) {
        tables::Airfoil::cl_cd(self, alpha, mach)
    }

    #[inline(always)]
    fn cl_cd_lanes(
        &self,
        alpha: &main_rotor::Lanes,
        mach: &main_rotor::Lanes,
    ) -> (main_rotor::Lanes, main_rotor::Lanes) {
        tables::Airfoil::cl_cd_lanes(self, alpha, mach)
    }
}
