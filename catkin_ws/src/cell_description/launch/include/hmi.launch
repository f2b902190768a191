<launch>
  <!-- The cell's HMI (cell_hmi): a web application served by a node of its own, never in the
       safety chain's process. It only requests: sessions from the session executor, starts and
       resets from the safety manager (its request channel and allow-list), which decide.
       Open the URL it prints (default http://127.0.0.1:8080/). -->
  <arg name="address" default="127.0.0.1" doc="the address it listens on; another than the loopback is a warning: anybody who reaches it can try to log in"/>
  <arg name="port" default="8080" doc="its TCP port"/>
  <arg name="database_url" default="$(eval 'sqlite://' + optenv('CELL_DATA_DIR', env('HOME') + '/.local/share/cell') + '/process.db')" doc="the cell's database (users, audit trail, sessions, QA)"/>
  <arg name="key_file" default="$(optenv CELL_KEY_FILE)" doc="the cell's safety key (its telegrams to the safety manager)"/>
  <arg name="initial_password_file" default="$(eval optenv('CELL_DATA_DIR', env('HOME') + '/.local/share/cell') + '/hmi_initial_password')" doc="when the database has no user: a 'supervisor' is made and its password written here (only this user can read it)"/>
  <arg name="uploads_dir" default="$(eval optenv('CELL_DATA_DIR', env('HOME') + '/.local/share/cell') + '/strategies')" doc="where uploaded strategies are stored, each in a folder of its name with its RAPID modules"/>
  <arg name="process_config" default="$(find cell_description)/config/process" doc="the catalogue and thresholds the session executor uses (an upload is checked against them)"/>
  <!-- Niced: the HMI gives way to the safety chain and the sensors on a shared computer. -->
  <node pkg="cell_hmi" type="cell_hmi" name="cell_hmi" output="screen" required="false" launch-prefix="nice -n 10">
    <param name="address" value="$(arg address)"/>
    <param name="port" value="$(arg port)"/>
    <param name="www_dir" value="$(find cell_hmi)/www"/>
    <param name="strategies_dir" value="$(find cell_process)/strategies"/>
    <param name="database_url" value="$(arg database_url)"/>
    <param name="key_file" value="$(arg key_file)"/>
    <param name="initial_password_file" value="$(arg initial_password_file)"/>
    <!-- Uploaded strategies (and those taken from the database) are checked as the session
         executor loads them, then stored here. -->
    <param name="uploads_dir" value="$(arg uploads_dir)"/>
    <param name="catalogue_file" value="$(arg process_config)/parameters.yaml"/>
    <param name="thresholds_file" value="$(arg process_config)/thresholds.yaml"/>
  </node>
</launch>
