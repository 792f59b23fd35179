<?xml version="1.0"?>
<!-- graspd hand-spec for the Allegro right hand of example-robot-data
     (robots/allegro_hand_description/urdf/allegro_right_hand.urdf; docs/method.md#hand-spec).
     Palm frame = palm_link: the palm faces +x, the fingers point along +z. -->
<graspd_hand_spec>
  <palm link="palm_link" center="0.011 0 -0.03" normal="1 0 0" finger="0 0 1"/>
  <open_pose>
    <!-- Thumb turned partly under the palm, its tip 3 cm clear of the object at the start;
         every other joint straight (0). -->
    <joint name="joint_12.0" value="0.6"/>
  </open_pose>
</graspd_hand_spec>
