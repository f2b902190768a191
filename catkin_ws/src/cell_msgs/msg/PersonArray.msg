Header header                     # frame_id: cell
PersonState[] people
