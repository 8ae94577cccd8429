// Stub for javac only: the signatures robotc's Sunrise backend may call, no behaviour.
package com.kuka.roboticsAPI.geometricModel;

public class LoadData {
    /** The mass, kg. */
    public void setMass(double mass) {
    }

    /** The centre of mass in the frame the load belongs to, mm. */
    public void setCenterOfMass(double x, double y, double z) {
    }
}
